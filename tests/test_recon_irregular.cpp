// Captures off a regular planar grid: point lists, random paired laser / sensor spots, a stepped
// (non-planar) wall, one detection spot with many laser spots, a one-point scan. rsd (phasor-field
// backprojection, recon/rsd/phasor_bp.h) and fbp (direct integration) reconstruct them by themselves;
// the light-cone methods refuse them naming the ones that work. Targets are synthesised from the
// measurement equation (recon/synthetic.h) at known positions, and must be found within one voxel
// (the grid's own quantisation; a sign, offset or gate error moves the peak by many), or within
// 2 cm where the volume's voxels are set to 1 cm.
#include <catch2/catch.hpp>

#include <cmath>
#include <complex>
#include <cstring>
#include <random>

#include "core/error.h"
#include "core/wall_frame.h"
#include "recon/method.h"
#include "recon/synthetic.h"
#include "test_captures.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

struct Peak {
    double x, y, z;
};

Peak peak(const Volume& v) {
    std::size_t best = 0;
    for (std::size_t i = 1; i < v.data.size(); ++i)
        if (v.data[i] > v.data[best]) best = i;
    const std::size_t iz = best % v.nz(), iy = (best / v.nz()) % v.ny(), ix = best / (v.nz() * v.ny());
    return {v.x[ix], v.y[iy], v.z[iz]};
}

double step(const std::vector<double>& a) { return a.size() > 1 ? a[1] - a[0] : 0.0; }

// The peak lies within one voxel of `t` along each axis (plus half a voxel: `t` falls between samples).
void check_within_voxel(const Volume& v, const Vec3& t, const char* what) {
    const Peak p = peak(v);
    INFO(what << ": peak (" << p.x << ", " << p.y << ", " << p.z << "), target (" << t.x << ", " << t.y << ", " << t.z
              << "), voxel (" << step(v.x) << ", " << step(v.y) << ", " << step(v.z) << ")");
    CHECK(std::abs(p.x - t.x) <= 1.5 * step(v.x) + 1e-9);
    CHECK(std::abs(p.y - t.y) <= 1.5 * step(v.y) + 1e-9);
    CHECK(std::abs(p.z - t.z) <= 1.5 * step(v.z) + 1e-9);
}

Params params(const char* method) {
    Params p;
    p.method = method;
    p.quiet = true;
    return p;
}

std::string input_error(const Capture& c, const Params& p) {
    try {
        find_method(p.method).run(c, p);
    } catch (const InputError& e) { return e.what(); }
    return "";
}

// The spectral engine's volume `a` and the direct sum's `b` of the same capture: the two are
// discretisations of one integral (README states they differ by up to 7.6 %, normalised l2, over a
// 48-sample wall), in the same units (their least-squares scale within 2 % of 1).
void check_same_volume(const Volume& a, const Volume& b) {
    REQUIRE(a.data.size() == b.data.size());
    double ab = 0, bb = 0, aa = 0;
    for (std::size_t i = 0; i < a.data.size(); ++i) {
        ab += double(a.data[i]) * b.data[i];
        bb += double(b.data[i]) * b.data[i];
        aa += double(a.data[i]) * a.data[i];
    }
    const double scale = ab / bb;
    double d2 = 0;
    for (std::size_t i = 0; i < a.data.size(); ++i) d2 += std::pow(a.data[i] - scale * b.data[i], 2);
    INFO("scale " << scale << ", difference " << std::sqrt(d2 / aa));
    CHECK(std::abs(scale - 1) < 0.02);
    CHECK(std::sqrt(d2 / aa) < 0.076);
}

const Vec3 kTarget(0.06, -0.04, 0.5);

// `n` random paired spots on the plane z = 0 within 1 m x 1 m: laser i and sensor i 0.25 m apart.
Capture paired_capture(std::size_t n, unsigned seed) {
    std::mt19937 g(seed);
    std::uniform_real_distribution<double> u(-0.5, 0.5), a(0, 2 * 3.14159265358979);
    std::vector<Vec3> l, s;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 x(u(g), u(g), 0);
        const double phi = a(g);
        l.push_back(x);
        s.push_back(x + Vec3(0.25 * std::cos(phi), 0.25 * std::sin(phi), 0));
    }
    Capture layout;
    layout.h_format = HFormat::T_Si;
    layout.laser_grid = WallGrid::list(l, std::vector<Vec3>(n, Vec3(0, 0, 1)));
    layout.sensor_grid = WallGrid::list(s, std::vector<Vec3>(n, Vec3(0, 0, 1)));
    layout.shape = {0, n};
    return synth_layout({{kTarget, 1.0}}, layout, test::synth_options(256, 0.008, 0.012));
}

// A confocal 32 x 32 grid over 0.8 m whose half x > 0 is stepped 15 cm towards the hidden scene.
Capture stepped_confocal() {
    Capture layout;
    layout.h_format = HFormat::T_Sx_Sy;
    layout.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.8, 0.8, 32, 32);
    for (Vec3& p : layout.sensor_grid.xyz)
        if (p.x > 0) p.z = 0.15;
    layout.laser_grid = layout.sensor_grid;
    layout.shape = {0, 32, 32};
    return synth_layout({{kTarget, 1.0}}, layout, test::synth_options(256, 0.008, 0.012));
}

}  // namespace

TEST_CASE("rsd --direct on a lattice equals the spectral engine", "[irregular][rsd]") {
    // Both evaluate the RSD convolution of the same wavefronts; the spectral engine's band-limited
    // transfer function and the direct sum's 1/r kernel are two discretisations of one integral,
    // which README states differ by up to 7.6 % (normalised l2) over a 48-sample wall.
    for (const char* scan : {"confocal", "single"}) {
        const SynthOptions o = test::synth_options(200, 0.0096, 0.01);
        Capture c = std::strcmp(scan, "confocal") == 0
                        ? synth_confocal({{Vec3(0.05, -0.08, 0.6), 1.0}}, 48, 48, 0.96, o)
                        : synth_single_laser({{Vec3(0.05, -0.08, 0.6), 1.0}}, Vec3(0.1, 0.1, 0), 48, 48, 0.96, o);
        Params p = params("rsd");
        const Volume a = find_method("rsd").run(c, p);
        p.direct = true;
        const Volume b = find_method("rsd").run(c, p);
        INFO(scan);
        check_same_volume(a, b);
        CHECK(b.info["engine"].get<std::string>().find("backprojection") != std::string::npos);
        check_within_voxel(b, Vec3(0.05, -0.08, 0.6), scan);
    }
}

TEST_CASE("rsd --direct on a Fourier-domain capture equals the spectral engine", "[irregular][rsd]") {
    // An F_ capture: the transform of a confocal point capture at uniformly spaced frequencies,
    // spaced so that its period in path (1 m) is shorter than every wall-to-voxel path (1.2-1.6 m):
    // the direct sum must evaluate the band at every path, as the spectral engine does.
    const SynthOptions o = test::synth_options(200, 0.0096, 0.01);
    const Capture t = synth_confocal({{Vec3(0.05, -0.08, 0.6), 1.0}}, 32, 32, 0.64, o);
    Capture c = t;
    c.h_format = HFormat::F_Sx_Sy;
    c.H.clear();
    const std::size_t P = t.spatial_size();
    for (double f = 4.0; f <= 30.0 + 1e-9; f += 1.0) c.frequencies.push_back(f);
    c.shape[0] = c.frequencies.size();
    c.Hf.assign(c.frequencies.size() * P, std::complex<float>(0, 0));
    for (std::size_t k = 0; k < c.frequencies.size(); ++k)
        for (std::size_t b = 0; b < t.nt(); ++b) {
            const double tb = t.t_start + (b + 0.5) * t.delta_t;
            const std::complex<double> e = std::polar(1.0, -2 * 3.14159265358979323846 * c.frequencies[k] * tb);
            for (std::size_t p = 0; p < P; ++p)
                c.Hf[k * P + p] += static_cast<std::complex<float>>(double(t.H[b * P + p]) * e);
        }
    Params p = params("rsd");
    p.volume.z_min = 0.4, p.volume.z_max = 0.8;
    const Volume a = find_method("rsd").run(c, p);
    p.direct = true;
    const Volume b = find_method("rsd").run(c, p);
    check_same_volume(a, b);
    check_within_voxel(b, Vec3(0.05, -0.08, 0.6), "F_ direct");
}

TEST_CASE("rsd and fbp find a target through random paired spots", "[irregular][rsd]") {
    Capture c = paired_capture(300, 7);
    REQUIRE(c.scan_kind() == ScanKind::PairedNonConfocal);
    for (const char* m : {"rsd", "fbp", "bp"}) {
        Params p = params(m);
        p.volume.voxel = 0.01;  // the random spots' nearest-neighbour spacing is ~3 cm
        p.volume.voxel_z = 0.01;
        p.volume.x_min = -0.2, p.volume.x_max = 0.2, p.volume.y_min = -0.2, p.volume.y_max = 0.2;
        p.volume.z_min = 0.3, p.volume.z_max = 0.7;
        const Volume v = find_method(m).run(c, p);
        const Peak pk = peak(v);
        INFO(m << ": peak (" << pk.x << ", " << pk.y << ", " << pk.z << ")");
        CHECK(length(Vec3(pk.x, pk.y, pk.z) - kTarget) < 0.02);
    }
    // The automatic volume of a paired list spans both sets of spots.
    const Volume v = find_method("rsd").run(c, params("rsd"));
    CHECK(v.x.front() < -0.5);
    CHECK(v.x.back() > 0.5);
    // Bit-identical for any thread count.
    Params p1 = params("rsd"), p2 = params("rsd");
    p1.threads = 1;
    p2.threads = 2;
    p1.volume.nz = p2.volume.nz = 24;
    const Volume a = find_method("rsd").run(c, p1), b = find_method("rsd").run(c, p2);
    REQUIRE(a.data.size() == b.data.size());
    CHECK(std::memcmp(a.data.data(), b.data.data(), 4 * a.data.size()) == 0);
}

TEST_CASE("a stepped wall: rsd and fbp find the target; the light-cone methods say what works", "[irregular]") {
    const Capture c = stepped_confocal();
    // Volumes live in the wall's frame, whose plane passes through the mean of the scan points:
    // here 7.5 cm in front of the lower half.
    const Vec3 t = wall_frame_of(c.sensor_grid).to_local(kTarget);
    REQUIRE(std::abs(t.z - (kTarget.z - 0.075)) < 1e-9);
    for (const char* m : {"rsd", "fbp"}) {
        Params p = params(m);
        p.volume.voxel_z = 0.01;
        p.volume.z_min = 0.3, p.volume.z_max = 0.7;
        const Volume v = find_method(m).run(c, p);
        const Peak pk = peak(v);
        INFO(m << ": peak (" << pk.x << ", " << pk.y << ", " << pk.z << ")");
        CHECK(std::abs(pk.x - t.x) <= 1.5 * step(v.x));
        CHECK(std::abs(pk.y - t.y) <= 1.5 * step(v.y));
        CHECK(std::abs(pk.z - t.z) < 0.02);
        CHECK(v.info.contains(m == std::string("rsd") ? "engine_reason" : "backprojection_reason"));
    }
    for (const char* m : {"lct", "fk", "pf-lct", "rsd-fresnel", "rsd-transient"}) {
        const std::string e = input_error(c, params(m));
        INFO(m << ": " << e);
        CHECK(e.find("not planar") != std::string::npos);
        CHECK(e.find("rsd") != std::string::npos);
        CHECK(e.find("--midpoint") == std::string::npos);  // it does not apply to confocal data
    }
}

TEST_CASE("a confocal point list is backprojected directly", "[irregular]") {
    Capture layout;
    layout.h_format = HFormat::T_Si;
    WallGrid g = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 0.8, 0.8, 24, 24);
    layout.sensor_grid = WallGrid::list(g.xyz, g.normals);
    layout.laser_grid = layout.sensor_grid;
    layout.shape = {0, g.size()};
    const Capture c = synth_layout({{kTarget, 1.0}}, layout, test::synth_options(256, 0.008, 0.012));
    REQUIRE(c.is_confocal());
    for (const char* m : {"bp", "fbp", "rsd"}) {
        Params p = params(m);
        p.volume.z_min = 0.3, p.volume.z_max = 0.7;
        const Volume v = find_method(m).run(c, p);
        check_within_voxel(v, kTarget, m);
    }
    const std::string e = input_error(c, params("lct"));
    CHECK(e.find("list") != std::string::npos);
    CHECK(e.find("fbp") != std::string::npos);
}

TEST_CASE("one detection spot and many laser spots: the automatic volume works", "[irregular]") {
    // As the random-illumination captures of the papers on irregular relay walls: a paired list
    // whose sensor point repeats. The wall spacing comes from the laser spots.
    std::mt19937 g(3);
    std::uniform_real_distribution<double> u(-0.4, 0.4);
    std::vector<Vec3> l;
    for (int i = 0; i < 200; ++i) l.push_back(Vec3(u(g), u(g), 0));
    Capture layout;
    layout.h_format = HFormat::T_Si;
    layout.laser_grid = WallGrid::list(l, std::vector<Vec3>(l.size(), Vec3(0, 0, 1)));
    layout.sensor_grid =
        WallGrid::list(std::vector<Vec3>(l.size(), Vec3(0.3, 0.2, 0)), std::vector<Vec3>(l.size(), Vec3(0, 0, 1)));
    layout.shape = {0, l.size()};
    const Capture c = synth_layout({{kTarget, 1.0}}, layout, test::synth_options(256, 0.008, 0.012));
    CHECK(wall_spacing(c) > 0.01);
    for (const char* m : {"rsd", "fbp"}) {
        Params p = params(m);
        p.volume.z_min = 0.3, p.volume.z_max = 0.7;
        p.volume.voxel_z = 0.01;
        Volume v;
        REQUIRE_NOTHROW(v = find_method(m).run(c, p));
        CHECK(v.x.front() < -0.35);  // spans the laser spots
        const Peak pk = peak(v);
        INFO(m << ": peak (" << pk.x << ", " << pk.y << ", " << pk.z << ")");
        CHECK(length(Vec3(pk.x, pk.y, pk.z) - kTarget) < 0.05);  // 200 random spots, ~4 cm apart
    }
}

TEST_CASE("a one-point scan gives a depth profile", "[irregular]") {
    Capture layout;
    layout.h_format = HFormat::T_Si;
    layout.laser_grid = WallGrid::list({Vec3(0, 0, 0)}, {Vec3(0, 0, 1)});
    layout.sensor_grid = WallGrid::list({Vec3(0, 0, 0)}, {Vec3(0, 0, 1)});
    layout.shape = {0, 1};
    const Capture c = synth_layout({{Vec3(0, 0, 0.5), 1.0}}, layout, test::synth_options(256, 0.008, 0.012));
    for (const char* m : {"bp", "rsd"}) {
        Volume v;
        REQUIRE_NOTHROW(v = find_method(m).run(c, params(m)));
        CHECK(v.nx() == 1);
        CHECK(v.ny() == 1);
        CHECK(std::abs(peak(v).z - 0.5) <= 1.5 * step(v.z));
    }
    Params p = params("bp");
    p.volume.x_min = -0.2;
    p.volume.x_max = 0.2;
    const std::string e = input_error(c, p);
    CHECK(e.find("--voxel") != std::string::npos);
    CHECK(e.find("coincide") != std::string::npos);
}
