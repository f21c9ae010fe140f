#include "recon/rsd/rsd_plan.h"

#include <algorithm>
#include <cmath>

#include "core/memory.h"
#include "recon/rsd/field_cameras.h"
#include "recon/rsd/rsd_driver.h"

namespace nlos::recon {

double estimate_peak(const RsdPlanShape& s, std::size_t fblock, std::size_t run, bool accumulate, std::size_t passes,
                     double* load_bytes) {
    const std::size_t nf = std::min(fblock, std::max<std::size_t>(s.nf_max, 1));
    double kept = 0, per_thread = 0;
    s.engine(nf, run, kept, per_thread);
    double camera = 0;
    if (!s.summed) {
        if (s.camera == RsdCamera::Transient)
            camera = 8.0 * run * nf * s.nout + 8.0 * s.threads * s.nyo * s.n_tr;
        else
            camera = (s.camera == RsdCamera::Photo ? 4.0 : 8.0) * (s.threads + 1) * run * s.nout;
    }
    const double wave = 8.0 * ((nf + passes - 1) / passes) * s.wall_points;  // one pass's wavefronts
    const double volume = 4.0 * s.frames * s.nout * s.nz;
    const double out = accumulate ? ComplexAccumulator::bytes(s.nout, s.nz) : volume;
    const double runbuf = s.summed ? 8.0 * s.plane_pixels * run : 0.0;
    const double batches = 8.0 * s.threads * 8 * s.plane_pixels;  // the spectra's forward transforms
    const std::size_t nblocks = (std::max<std::size_t>(s.nf_max, 1) + nf - 1) / nf;
    // Loading a block: its wavefronts (and the streamed tile they are made from) and kept spectra;
    // the output is already held from the second block on, or from the first with an accumulator.
    // From the second block on, the summed camera's run buffer is held too (made once, reused).
    const double held = (accumulate || nblocks > 1 ? out : 0.0) + (nblocks > 1 ? runbuf : 0.0);
    const double load = wave + s.tile_bytes + kept + batches + held;
    const double running = kept + runbuf + camera + s.threads * per_thread + out;
    if (load_bytes) *load_bytes = load;
    return std::max(load, running);
}

nlohmann::json MemoryPlan::info() const {
    return {{"estimate_bytes", bytes},          {"budget_bytes", budget},     {"frequency_block", fblock},
            {"frequency_blocks", nblocks},      {"wavefront_passes", passes}, {"planes_per_run", run},
            {"complex_accumulator", accumulate}};
}

MemoryPlan plan_memory(const RsdPlanShape& s, double budget, long frequency_block, bool given) {
    const std::size_t nf1 = std::max<std::size_t>(s.nf_max, 1);
    std::vector<std::size_t> blocks;
    if (s.camera == RsdCamera::Transient)
        blocks = {nf1};
    else if (frequency_block > 0)
        blocks = {std::min(nf1, static_cast<std::size_t>(frequency_block))};
    else
        for (std::size_t b = nf1;; b = (b + 1) / 2) {
            blocks.push_back(b);
            if (b <= 8) break;
        }
    // Planes per run, longest first. The summed camera inverts a run of planes at once (up to 64, as
    // many as fit 128 MiB: each run repeats the terms' band-limit decisions and phasors, about 40% of
    // a run at 16 planes, 10% at 64), down to 4; the field cameras hold per-thread sums of a run (8
    // planes; the transient camera the fields of every frequency of its run, so as many planes as
    // fit a quarter of the budget), down to 1.
    const double plane_bytes = 8.0 * s.plane_pixels;
    auto runs_for = [&](std::size_t fb) {
        std::size_t r;
        if (s.summed)
            r = std::clamp<std::size_t>(static_cast<std::size_t>((128.0 * (1 << 20)) / plane_bytes), 8, 64);
        else if (s.camera == RsdCamera::Transient)
            r = std::clamp<std::size_t>(static_cast<std::size_t>(0.25 * budget / (8.0 * fb * s.nout)), 1, 8);
        else
            r = 8;
        r = std::max<std::size_t>(1, std::min(r, s.sec_planes));
        std::vector<std::size_t> out;
        for (const std::size_t least = s.summed ? std::min<std::size_t>(4, r) : 1;; r = std::max(least, r / 2)) {
            out.push_back(r);
            if (r == least) break;
        }
        return out;
    };
    MemoryPlan mp;
    mp.nf_max = s.nf_max;
    mp.budget = budget;
    const std::vector<std::size_t> pass_counts =
        s.summed ? std::vector<std::size_t>{1, 2, 4} : std::vector<std::size_t>{1};
    for (std::size_t fb : blocks) {
        const std::size_t nb = (nf1 + fb - 1) / fb;
        const bool acc = s.camera == RsdCamera::Gated && (s.needs_accumulator_anyway || nb > 1);
        for (std::size_t passes : pass_counts) {
            if (passes > std::min(fb, nf1)) break;
            for (std::size_t run : runs_for(fb)) {
                mp.fblock = fb;
                mp.nblocks = nb;
                mp.passes = passes;
                mp.run = run;
                mp.accumulate = acc;
                double load = 0;
                mp.bytes = estimate_peak(s, fb, run, acc, passes, &load);
                if (mp.bytes > budget * kMemorySafety) continue;
                mp.fits = true;
                // The machine's budget: a second pass (up to four) while loading is the peak.
                if (!given)
                    while (s.summed && load >= mp.bytes && mp.passes < 4 && 2 * mp.passes <= std::min(fb, nf1)) {
                        double next_load = 0;
                        const double next = estimate_peak(s, fb, run, acc, 2 * mp.passes, &next_load);
                        if (!(next < mp.bytes)) break;
                        mp.passes *= 2;
                        mp.bytes = next;
                        load = next_load;
                    }
                return mp;
            }
        }
    }
    return mp;
}

}  // namespace nlos::recon
