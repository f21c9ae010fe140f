// What core says about a capture's layout: tal's HFormat table and the format predicates, checked
// against tal's member names; the scan kinds; the signed FFT index; the thread limit.
#include <catch2/catch.hpp>

#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <tbb/global_control.h>
#include <tbb/info.h>

#include "core/capture.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/threads.h"

using namespace nlos;

namespace {

// The axis tokens of a tal name: "T_Lx_Ly_Sx_Sy" -> {"Lx", "Ly", "Sx", "Sy"}.
std::vector<std::string> axes_of(const std::string& name) {
    std::vector<std::string> out;
    std::stringstream ss(name.substr(2));
    for (std::string t; std::getline(ss, t, '_');) out.push_back(t);
    return out;
}

Capture capture_with(std::vector<Vec3> sensors, std::vector<Vec3> lasers) {
    Capture c;
    c.h_format = HFormat::T_Si;
    c.shape = {4, sensors.size()};
    std::vector<Vec3> n(sensors.size(), Vec3(0, 0, 1)), nl(lasers.size(), Vec3(0, 0, 1));
    c.sensor_grid = WallGrid::list(std::move(sensors), n);
    c.laser_grid = WallGrid::list(std::move(lasers), nl);
    return c;
}

}  // namespace

TEST_CASE("every HFormat member round-trips, and the predicates follow tal's names") {
    const auto& members = hformat_members();
    REQUIRE(members.size() == 9);
    CHECK(members.front() == std::make_pair(std::string("UNKNOWN"), 0));
    for (std::size_t k = 1; k < members.size(); ++k) {
        const std::string& name = members[k].first;
        INFO(name);
        HFormat f = hformat_from_int(members[k].second, "H_format");
        CHECK(to_string(f) == name);
        const auto axes = axes_of(name);
        bool laser_axes = false;
        for (auto& a : axes) laser_axes |= a[0] == 'L';
        CHECK(is_fourier(f) == (name[0] == 'F'));
        CHECK(is_exhaustive_format(f) == laser_axes);
        CHECK(is_paired_format(f) == !laser_axes);
        CHECK(is_grid_format(f) == (axes.back() == "Sy"));
        CHECK(hformat_rank(f) == 1 + axes.size());
    }
    CHECK(std::string(to_string(HFormat::Unknown)) == "UNKNOWN");
    CHECK(hformat_rank(HFormat::Unknown) == 0);
    CHECK_FALSE(is_exhaustive_format(HFormat::Unknown));
    CHECK_FALSE(is_paired_format(HFormat::Unknown));
    CHECK_FALSE(is_grid_format(HFormat::Unknown));
    try {
        hformat_from_int(5, "f.h5: H_format");
        FAIL("5 is not an HFormat");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()) ==
              "f.h5: H_format: value 5 is not a known H format (tal's HFormat: T_Sx_Sy 1, T_Lx_Ly_Sx_Sy 2, T_Si 3, "
              "T_Li_Si 4, F_Sx_Sy 10, F_Lx_Ly_Sx_Sy 11, F_Si 12, F_Li_Si 13)");
    }
    CHECK_THROWS_AS(hformat_from_int(0, "H_format"), InputError);
}

TEST_CASE("scan kinds and their names") {
    const std::vector<Vec3> s = {Vec3(0, 0, 0), Vec3(0.1, 0, 0)};
    Capture confocal = capture_with(s, s);
    CHECK(confocal.scan_kind() == ScanKind::Confocal);
    CHECK(scan_type_name(confocal) == "confocal");
    Capture single = capture_with(s, {Vec3(0.5, 0, 0)});
    CHECK(single.scan_kind() == ScanKind::SingleLaser);
    CHECK(scan_type_name(single) == "single-laser");
    Capture paired = capture_with(s, {Vec3(0.5, 0, 0), Vec3(0.6, 0, 0)});
    CHECK(paired.scan_kind() == ScanKind::PairedNonConfocal);
    CHECK(scan_type_name(paired) == "paired non-confocal");
    Capture exhaustive = capture_with(s, {Vec3(0.5, 0, 0), Vec3(0.6, 0, 0)});
    exhaustive.h_format = HFormat::T_Li_Si;
    exhaustive.shape = {4, 2, 2};
    CHECK(exhaustive.scan_kind() == ScanKind::Exhaustive);
    CHECK(scan_type_name(exhaustive) == "exhaustive");
    // Fourier-domain data keep their scan kind; the scan type name says the domain.
    confocal.h_format = HFormat::F_Si;
    CHECK(confocal.scan_kind() == ScanKind::Confocal);
    CHECK(scan_type_name(confocal) == "Fourier-domain");
}

TEST_CASE("fft_signed_index: the residue of the bin in numpy's fftfreq range") {
    for (std::size_t n = 1; n <= 9; ++n) {
        const long lo = -static_cast<long>(n / 2), hi = static_cast<long>((n + 1) / 2) - 1;
        std::set<long> seen, positions;
        for (std::size_t i = 0; i < n; ++i) {
            INFO("n " << n << " bin " << i);
            long s = fft_signed_index(i, n);
            CHECK(s >= lo);
            CHECK(s <= hi);
            CHECK(((s % long(n)) + long(n)) % long(n) == long(i));
            CHECK(fft_centred_position(i, n) == static_cast<std::size_t>(s - lo));
            seen.insert(s);
            positions.insert(static_cast<long>(fft_centred_position(i, n)));
        }
        CHECK(seen.size() == n);
        CHECK(positions.size() == n);
    }
}

TEST_CASE("ThreadLimit caps TBB and FFTW for its scope and restores FFTW's count") {
    const int before = fft_threads();
    {
        const ThreadLimit limit(1);
        CHECK(fft_threads() == 1);
        CHECK(tbb::global_control::active_value(tbb::global_control::max_allowed_parallelism) == 1);
        CHECK(limit.run([] { return thread_slots(); }) == 1);
    }
    CHECK(fft_threads() == before);
    {
        const ThreadLimit none(0);
        CHECK(fft_threads() == static_cast<int>(tbb::info::default_concurrency()));
        CHECK(none.run([] { return thread_slots(); }) == thread_slots());
    }
    CHECK(fft_threads() == before);
}
