// The RSD driver's memory plan (rsd_driver.cpp): how many of the band's frequencies are propagated
// at a time (a frequency block) and how many depth planes a run holds, chosen before any heavy work
// so the whole reconstruction's peak stays within a budget (--max-memory, else the memory the
// machine has available, times core/memory.h's kMemorySafety).
//
// What a reconstruction holds, by stage (bytes; nout = output samples a plane, nz planes):
//  - the capture: nothing when it is streamed from its file (core/capture_stream.h), else the
//    caller's and not counted; the wavefront stage's tile of a streamed capture;
//  - loading a block: its wavefronts (8 x block x wall points), the engine's kept spectra of the
//    block and the transforms' batches;
//  - running: the kept spectra, the run buffers (the summed camera's spectral planes, the field
//    cameras' per-thread sums) and the engine's per-thread work;
//  - the output: 4 x frames x nout x nz, or, when the complex field must be summed over laser points
//    or frequency blocks before its magnitude, the volume plus its imaginary parts (8 x nout x nz,
//    recon/rsd/field_cameras.h's ComplexAccumulator), held from the first block on.
// Blocks cost one more pass over the capture and (summed camera) one more inverse transform per
// plane each; wavefront passes one more pass over the capture; shorter runs repeat the summed
// camera's per-term band-limit decisions. The plan takes the fewest blocks that fit, then the
// fewest passes, then the longest run.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace nlos::recon {

enum class RsdCamera;

// What the plan needs to know of one reconstruction.
struct RsdPlanShape {
    bool summed = false;  // the confocal time-gated camera (spectral sum over frequencies)
    RsdCamera camera{};
    bool needs_accumulator_anyway = false;  // several laser points (exhaustive gated data)
    std::size_t threads = 1, frames = 1, nout = 0, nz = 0, nyo = 0, n_tr = 0;
    std::size_t plane_pixels = 0;  // the padded spectral plane
    std::size_t wall_points = 0;   // wavefront values a frequency
    std::size_t nf_max = 0;        // the largest section's band
    std::size_t sec_planes = 0;    // the largest section's planes
    double tile_bytes = 0;         // the streamed capture's tile (0: resident)
    // The engine's layout for a block of `fblock` frequencies of the largest band and runs of `run`
    // planes: kept spectra and work per thread (built without data).
    std::function<void(std::size_t fblock, std::size_t run, double& kept, double& per_thread)> engine;
};

struct MemoryPlan {
    std::size_t fblock = 0, nblocks = 1, run = 1, nf_max = 0;
    // The summed camera forms a block's wavefronts in this many parts, each loaded into the block's
    // spectra and freed before the next is made (one more pass over the capture each).
    std::size_t passes = 1;
    double bytes = 0;  // the estimated peak
    bool accumulate = false;
    bool fits = false;
    double budget = 0;
    nlohmann::json info() const;
};

// The estimated peak of a plan (bytes), and of its loading stage alone.
double estimate_peak(const RsdPlanShape& s, std::size_t fblock, std::size_t run, bool accumulate,
                     std::size_t passes = 1, double* load_bytes = nullptr);

// The plan: frequency_block > 0 fixes the block (--frequency-block), else the fewest blocks (the
// band halved) whose estimate fits budget * kMemorySafety; within a block size the fewest
// wavefront passes (summed camera: 1, 2, 4), then the longest run that fits. Where the budget is
// the machine's (given = false), the summed camera still takes a second pass (up to four) while
// loading is the peak, since a pass over the capture costs a fraction of the run. When nothing
// fits, the smallest plan with fits = false (the caller refuses).
MemoryPlan plan_memory(const RsdPlanShape& s, double budget, long frequency_block, bool given = true);

}  // namespace nlos::recon
