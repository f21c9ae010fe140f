// The RSD memory plan (recon/rsd/rsd_plan.h): its estimate must bound what a reconstruction really
// holds (the process's peak resident set above what it held before, the capture being the caller's)
// and not exceed it by more than 1.5x, for every camera and at sizes where the plan's buffers, not
// the process's fixed costs, dominate; and a budget must be met by blocks and shorter runs.
#include <catch2/catch.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

#include "core/error.h"
#include "core/memory.h"
#include "recon/method.h"
#include "recon/rsd/rsd_driver.h"
#include "recon/rsd/rsd_plan.h"
#include "recon/synthetic.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

Capture target_capture(const std::string& scan, std::size_t n, std::size_t bins) {
    SynthOptions so;
    so.bins = bins;
    so.delta_t = 0.0096;
    const double depth = 0.5 * so.delta_t * bins;
    const std::vector<PointTarget> pts = {{{0.1, -0.2, 0.45 * depth}, 1.0}, {{-0.3, 0.25, 0.6 * depth}, 1.0}};
    if (scan == "single") return synth_single_laser(pts, Vec3(0, 0, 0), n, n, 2.0, so);
    if (scan == "exhaustive") return synth_exhaustive(pts, 2, 2, n, n, 2.0, so);
    return synth_confocal(pts, n, n, 2.0, so);
}

struct Measured {
    double held = 0, estimate = 0;
};

// The peak the run adds to what the process held before it (a first run makes the FFT plans and
// the threads, which the estimate does not count).
Measured measure(const Capture& c, Params p) {
    p.quiet = true;
    const MethodInfo& m = find_method(p.method);
    m.run(c, p);
    if (!reset_peak_memory()) return {};
    const double before = resident_memory_bytes();
    const Volume v = m.run(c, p);
    Measured r;
    r.held = peak_memory_bytes() - before;
    r.estimate = v.info["peak_memory_estimate_bytes"].get<double>();
    return r;
}

}  // namespace

TEST_CASE("the RSD memory estimate bounds the measured peak, within 1.5x") {
#if defined(__SANITIZE_ADDRESS__)
    WARN("AddressSanitizer's shadow memory and redzones change the resident set: not measured");
    return;
#endif
    struct Case {
        const char* method;
        const char* scan;
        std::size_t n, bins;
        long block;
        double max_memory;
    };
    const Case cases[] = {
        {"rsd", "confocal", 128, 512, 0, 0},
        {"rsd", "confocal", 192, 512, 0, 0},
        {"rsd", "confocal", 128, 512, 24, 0},
        {"rsd", "confocal", 160, 512, 0, 120.0 * (1 << 20)},
        {"rsd-fresnel", "confocal", 128, 512, 0, 0},
        {"rsd-perspective", "confocal", 96, 512, 0, 0},
        {"rsd-photo", "confocal", 96, 384, 0, 0},
        {"rsd", "single", 96, 384, 0, 0},
        {"rsd", "single", 96, 384, 16, 0},
        {"rsd", "exhaustive", 80, 256, 0, 0},
        {"rsd-transient", "confocal", 64, 256, 0, 0},
    };
    for (const Case& k : cases) {
        const Capture c = target_capture(k.scan, k.n, k.bins);
        Params p;
        p.method = k.method;
        p.frequency_block = k.block;
        p.max_memory_bytes = k.max_memory;
        if (std::string(k.method) == "rsd-transient") p.frames = 16;
        const Measured r = measure(c, p);
        if (r.held == 0) {
            WARN("no /proc/self/clear_refs: peak not measured");
            return;
        }
        INFO(k.method << " " << k.scan << " " << k.n << "^2 x " << k.bins << " block " << k.block << ": held "
                      << r.held / 1048576 << " MiB, estimate " << r.estimate / 1048576 << " MiB");
        // 5 % and 4 MiB: what the estimate leaves out (per-thread scratch, the FFT plans' own
        // buffers, the allocator's bookkeeping) and the 2 MiB granularity of huge-page buffers.
        CHECK(r.held <= 1.05 * r.estimate + 4.0 * (1 << 20));
        CHECK(r.estimate <= 1.5 * r.held);
        if (k.max_memory > 0) CHECK(r.estimate <= kMemorySafety * k.max_memory);
    }
}

TEST_CASE("the plan meets a budget with blocks and shorter runs, and refuses below its floor") {
    RsdPlanShape s;
    s.summed = true;
    s.camera = RsdCamera::Gated;
    s.threads = 2;
    s.nout = 256 * 256;
    s.nz = 258;
    s.plane_pixels = 512 * 512;
    s.wall_points = 256 * 256;
    s.nf_max = 241;
    s.sec_planes = 258;
    // kept spectra proportional to the block, 8 bytes for 55 % of the padded plane per frequency
    s.engine = [&](std::size_t fb, std::size_t, double& kept, double& per_thread) {
        kept = 8.0 * 0.55 * s.plane_pixels * fb;
        per_thread = 8.0 * s.nout;
    };
    const MemoryPlan whole = plan_memory(s, 1e12, 0);
    CHECK(whole.fits);
    CHECK(whole.nblocks == 1);
    CHECK(!whole.accumulate);
    CHECK(whole.run == 64);  // as many 2 MiB planes as fit 128 MiB
    double last = whole.bytes;
    for (double budget : {0.8 * whole.bytes, 0.6 * whole.bytes, 0.45 * whole.bytes}) {
        const MemoryPlan mp = plan_memory(s, budget / kMemorySafety, 0);
        INFO("budget " << budget / 1048576 << " MiB: " << mp.nblocks << " blocks, runs of " << mp.run);
        CHECK(mp.fits);
        CHECK(mp.bytes <= budget);
        CHECK(mp.bytes <= last);
        CHECK((mp.nblocks > 1 || mp.run < whole.run));
        if (mp.nblocks > 1) CHECK(mp.accumulate);
        last = mp.bytes;
    }
    // The floor: the volume and its imaginary parts (8 bytes a voxel) and more.
    const MemoryPlan none = plan_memory(s, 8.0 * s.nout * s.nz, 0);
    CHECK(!none.fits);
    // A given block is kept.
    CHECK(plan_memory(s, 1e12, 61).fblock == 61);
    CHECK(plan_memory(s, 1e12, 61).nblocks == 4);
}

TEST_CASE("wavefront passes and frequency blocks leave the volume as the whole band makes it") {
    const Capture c = target_capture("confocal", 96, 512);
    Params p;
    p.method = "rsd";
    p.quiet = true;
    const MethodInfo& m = find_method("rsd");
    const Volume whole = m.run(c, p);
    REQUIRE(whole.info["memory_plan"]["wavefront_passes"].get<int>() == 1);
    const double need = whole.info["memory_plan"]["estimate_bytes"].get<double>();
    float peak = 0;
    for (float x : whole.data) peak = std::max(peak, x);
    bool passes_seen = false, blocks_seen = false, identical_seen = false;
    std::map<int, std::vector<float>> one_pass;  // one-pass volumes by run length
    // Budgets from just below the default plan's need downwards: the plan takes a shorter run, then
    // more wavefront passes, then more blocks.
    for (double f = 0.98; f > 0.3 && !(passes_seen && blocks_seen); f *= 0.93) {
        p.max_memory_bytes = f * need / kMemorySafety;
        Volume v;
        try {
            v = m.run(c, p);
        } catch (const InputError&) {
            break;  // below the floor
        }
        const auto& plan = v.info["memory_plan"];
        INFO("budget " << f << " x the default's need: " << plan.dump());
        CHECK(plan["estimate_bytes"].get<double>() <= f * need);
        passes_seen = passes_seen || plan["wavefront_passes"].get<int>() > 1;
        blocks_seen = blocks_seen || plan["frequency_blocks"].get<int>() > 1;
        // Passes keep the same coefficients; a shorter run restarts each term's phasor recurrence
        // (at most 64 steps of float rounding each) and blocks sum the nf terms in another order:
        // within 64 nf 2^-24 of the peak (each term is at most the peak).
        const double nf = whole.info["frequencies"].get<double>();
        double worst = 0;
        for (std::size_t i = 0; i < v.data.size(); ++i)
            worst = std::max(worst, std::abs(double(v.data[i]) - whole.data[i]));
        CHECK(worst <= 64 * nf * std::ldexp(1.0, -24) * peak);
        // The same runs in any number of passes: bit for bit.
        if (plan["frequency_blocks"].get<int>() == 1) {
            const int run = plan["planes_per_run"].get<int>();
            if (plan["wavefront_passes"].get<int>() == 1) {
                one_pass.emplace(run, v.data);
            } else if (one_pass.count(run)) {
                identical_seen = true;
                std::size_t differ = 0;
                for (std::size_t i = 0; i < v.data.size(); ++i) differ += v.data[i] != one_pass[run][i];
                CHECK(differ == 0);
            }
        }
    }
    CHECK(identical_seen);
    CHECK(passes_seen);
    CHECK(blocks_seen);
}
