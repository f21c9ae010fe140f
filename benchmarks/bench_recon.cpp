// Reconstruction speed and memory: one method on one synthetic confocal capture per process, so
// the peak resident memory (VmHWM) belongs to that method alone. Prints one CSV row:
//   method,nx,ny,nt,seconds,peak_rss_bytes,capture_bytes,fft_floor_seconds,fft_floor_desc,peak_error_vox,voxels,
//   fft_planning_seconds (of `seconds`: measuring plans, or reading them from wisdom; see core/fft.h)
// fft_floor: the FFTs the method cannot avoid, timed in the same process after the method ran
// (LCT, f-k: a forward r2c and an inverse c2r 3D FFT of the zero-padded 2Nt x 2Nx x 2Ny cube;
// RSD: the temporal FFT of every wall point, one forward 2D FFT of the padded wall per kept
// frequency and the inverse 2D FFTs its camera needs; the counts come from the volume's info).
// --wall-size scales the wall and the targets' lateral positions together (default 2 m), so a
// scaling run can keep the wall spacing fixed while N grows.
// Usage: bench_recon --method lct --n 64 --bins 512 [--threads 2] [--sections S] [--frequency-block F]
//        [--scan confocal|single] [--repeat R (median of R runs in the process)]
//        [--wall-size 2] [--filter laplacian|log] [--frames F]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <mutex>

#include "benchmarks/bench_main.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"
#include "recon/method.h"
#include "recon/recon_job.h"
#include "recon/synthetic.h"

using namespace nlos;

// Seconds for `repeats` executions of a batched c2c FFT, after one untimed warm-up run (page faults).
static double time_fft(const std::vector<int>& dims, int howmany, int repeats) {
    std::size_t n = howmany;
    for (int d : dims) n *= d;
    FftBuffer buf(n);
    for (std::size_t i = 0; i < n; ++i) buf[i] = cfloat(static_cast<float>(i % 13), 0.0f);
    FftPlan fwd(dims, howmany, buf.data(), buf.data(), FFTW_FORWARD);
    fwd.execute(buf.data(), buf.data());
    Timer t;
    for (int r = 0; r < repeats; ++r) fwd.execute(buf.data(), buf.data());
    return t.seconds();
}

// Seconds for a batch of `howmany` contiguous real-to-complex FFTs of n points, after a warm-up.
static double time_r2c_batch(int n, int howmany) {
    const int h = n / 2 + 1;
    FftBuffer in((static_cast<std::size_t>(n) * howmany + 1) / 2), out(static_cast<std::size_t>(h) * howmany);
    float* r = reinterpret_cast<float*>(in.data());
    FftPlan p(fft_make_plan(0, true, [&](unsigned fl) {
        return fftwf_plan_many_dft_r2c(1, &n, howmany, r, nullptr, 1, n, reinterpret_cast<fftwf_complex*>(out.data()),
                                       nullptr, 1, h, fl);
    }));
    for (std::size_t i = 0; i < static_cast<std::size_t>(n) * howmany; ++i) r[i] = static_cast<float>(i % 11);
    p.execute();
    Timer t;
    p.execute();
    return t.seconds();
}

// Seconds for one forward r2c and one inverse c2r 3D FFT of real data (what LCT and f-k need at
// least), in place, after an untimed warm-up.
static double time_r2c_pair(int n0, int n1, int n2) {
    std::size_t nc = static_cast<std::size_t>(n0) * n1 * (n2 / 2 + 1);
    FftBuffer buf(nc);
    float* r = reinterpret_cast<float*>(buf.data());
    fftwf_complex* c = reinterpret_cast<fftwf_complex*>(buf.data());
    // The project's planning policy (core/fft.h), as the methods plan: on the empty buffer.
    FftPlan pf(fft_make_plan(0, true, [&](unsigned fl) { return fftwf_plan_dft_r2c_3d(n0, n1, n2, r, c, fl); }));
    FftPlan pb(fft_make_plan(0, true, [&](unsigned fl) { return fftwf_plan_dft_c2r_3d(n0, n1, n2, c, r, fl); }));
    for (std::size_t i = 0; i < 2 * nc; ++i) r[i] = static_cast<float>(i % 7);
    pf.execute();
    pb.execute();
    Timer t;
    pf.execute();
    pb.execute();
    return t.seconds();
}

static int run(int argc, char** argv);

// Bad input (an unknown method, a volume that does not fit in memory) is exit 2 with its message.
int main(int argc, char** argv) {
    return bench_main("bench_recon", [&] { return run(argc, argv); });
}

static int run(int argc, char** argv) {
    CLI::App app{"Reconstruction benchmark on a synthetic confocal capture"};
    std::string method = "lct";
    std::size_t n = 64, bins = 512;
    int threads = 0, sections = 1, fblock = 0;
    double wall = 2.0;
    std::string filter = "laplacian";
    app.add_option("--method", method, "Method name (nlos recon --method)");
    app.add_option("--sections", sections, "rsd*: depth sections");
    app.add_option("--frequency-block", fblock, "rsd*: frequencies propagated at a time (0: all)");
    app.add_option("--n", n, "Wall points per side");
    app.add_option("--bins", bins, "Time bins");
    app.add_option("--threads", threads, "Threads (0: all)");
    app.add_option("--wall-size", wall, "Wall side (m); the targets' lateral positions scale with it")
        ->check(CLI::PositiveNumber);
    app.add_option("--filter", filter, "fbp: laplacian | log");
    int frames = 0, repeat = 1;
    std::string scan = "confocal";
    bool direct = false;
    app.add_flag("--direct", direct, "bp, fbp: direct ellipsoidal integration (default: through the light cone)");
    app.add_option("--scan", scan,
                   "Synthetic scan: confocal | single (one laser point at the wall centre) | exhaustive (4 x 4 "
                   "laser points over the wall)")
        ->check(CLI::IsMember({"confocal", "single", "exhaustive"}));
    app.add_option("--frames", frames, "rsd-transient: output frames (0: every bin)");
    app.add_option("--repeat", repeat, "Runs of the method in this process; the time printed is their median")
        ->check(CLI::PositiveNumber);
    std::string write_to, read_from;
    double max_memory_gib = 0;
    app.add_option("--max-memory", max_memory_gib, "rsd*: memory budget of the plan (GiB; 0: the available memory)");
    app.add_option("--write-capture", write_to,
                   "Write the synthetic capture to this tal HDF5 file (contiguous H) and exit");
    app.add_option("--capture", read_from,
                   "Reconstruct this file (written by --write-capture with the same --n, --bins, --scan, "
                   "--wall-size, or rechunked) instead of the capture made in memory: as nlos recon reads it, "
                   "streamed for the methods that stream");
    CLI11_PARSE(app, argc, argv);
    const ThreadLimit limit(threads);

    // Three point targets inside a 2 m x 2 m wall's view, 32 ps bins (0.96 cm of path).
    recon::SynthOptions so;
    so.bins = bins;
    so.delta_t = 0.0096;
    so.t_start = 0;
    double depth_max = 0.5 * so.delta_t * bins;
    double s = wall / 2.0;
    std::vector<recon::PointTarget> pts = {{{0.1 * s, -0.2 * s, 0.45 * depth_max}, 1.0},
                                           {{-0.3 * s, 0.25 * s, 0.6 * depth_max}, 1.0},
                                           {{0.0, 0.0, 0.75 * depth_max}, 1.0}};
    // Single laser: one laser point at the wall's centre (paths laser -> point -> sensor).
    const auto& m = recon::find_method(method);
    Capture c;
    if (read_from.empty()) {
        c = scan == "single"       ? recon::synth_single_laser(pts, Vec3(0, 0, 0), n, n, wall, so)
            : scan == "exhaustive" ? recon::synth_exhaustive(pts, 4, 4, n, n, wall, so)
                                   : recon::synth_confocal(pts, n, n, wall, so);
    } else {
        recon::ReconJob job;
        job.input = read_from;
        c = job.read(m);
        if (c.nt() != bins || c.sensor_grid.nx() != n)
            throw InputError(read_from, "not a capture of --n x --n x --bins");
    }
    if (!write_to.empty()) {
        write_capture(write_to, c);
        return 0;
    }
    double capture_bytes = sizeof(float) * static_cast<double>(c.element_count());

    recon::Params p;
    p.method = method;
    p.threads = threads;
    p.sections = sections;
    p.frequency_block = fblock;
    p.max_memory_bytes = max_memory_gib * 1024.0 * 1024.0 * 1024.0;
    p.filter = filter;
    p.frames = frames;
    p.direct = direct;
    p.quiet = true;
    p.input_path = read_from.empty() ? "synthetic" : read_from;
    Volume v;
    std::vector<double> times;
    for (int r = 0; r < repeat; ++r) {
        Timer t;
        v = m.run(c, p);
        times.push_back(t.seconds());
    }
    std::sort(times.begin(), times.end());
    double secs = times[times.size() / 2];
    double peak = peak_memory_bytes();
    double plan_s = fft_planning_seconds();  // the method's share of `secs` spent in FFTW's planner

    // Error of the brightest voxel against the nearest true target, in voxels.
    // (rsd-transient: the brightest voxel of the whole movie.)
    std::size_t best = 0;
    for (std::size_t i = 0; i < v.data.size(); ++i)
        if (std::abs(v.data[i]) > std::abs(v.data[best])) best = i;
    best %= v.voxels();
    std::size_t iz = best % v.nz(), iy = (best / v.nz()) % v.ny(), ix = best / (v.nz() * v.ny());
    double dx = v.nx() > 1 ? v.x[1] - v.x[0] : 1, dz = v.nz() > 1 ? v.z[1] - v.z[0] : 1;
    // rsd-perspective: plane iz's lateral axes are x[nx/2] + (x - x[nx/2]) * scale[iz] (likewise y),
    // and its voxel is dx * scale[iz].
    double sc = 1;
    if (v.info.contains("perspective")) sc = v.info["perspective"]["scale"][iz].get<double>();
    double px = v.x[v.nx() / 2] + (v.x[ix] - v.x[v.nx() / 2]) * sc;
    double py = v.y[v.ny() / 2] + (v.y[iy] - v.y[v.ny() / 2]) * sc;
    double err = 1e30;
    for (auto& q : pts) {
        double ex = (px - q.position.x) / (dx * sc), ey = (py - q.position.y) / (dx * sc),
               ez = (v.z[iz] - q.position.z) / dz;
        err = std::min(err, std::sqrt(ex * ex + ey * ey + ez * ez));
    }

    double floor_s = 0;
    std::string floor_desc;
    int N = static_cast<int>(n), T = static_cast<int>(bins);
    if (method == "lct" || method == "fk" || method == "pf-lct") {
        floor_s = time_r2c_pair(2 * T, 2 * N, 2 * N);
        floor_desc =
            "r2c + c2r 3D FFT " + std::to_string(2 * T) + "x" + std::to_string(2 * N) + "x" + std::to_string(2 * N);
    } else if (method.rfind("rsd", 0) == 0 && v.info.contains("frequencies") && v.info.contains("padded_grid")) {
        // The confocal gated cameras (rsd, rsd-fresnel, rsd-perspective) sum frequencies in the
        // spectral domain: one inverse 2D FFT per plane and frequency block. rsd-photo and
        // rsd-transient need one per (frequency, plane), and rsd-transient one temporal FFT per
        // voxel to make its frames. Per depth section (info.sections: its z range and kept
        // frequencies): one forward 2D FFT per frequency. The temporal FFT of the capture is a
        // batch of real-to-complex transforms of the bins.
        int px = v.info["padded_grid"][0].get<int>(), py = v.info["padded_grid"][1].get<int>();
        int fblk = std::max(1, v.info.value("frequency_block", 1));
        bool per_block = v.info.value("engine", std::string()).rfind("spectral sum", 0) == 0;
        int nf = 0, ninv = 0;
        for (const auto& sec : v.info["sections"]) {
            double z0 = sec["z"][0].get<double>(), z1 = sec["z"][1].get<double>();
            int f = sec["frequencies"].get<int>(), planes = 0;
            for (double z : v.z) planes += z >= z0 - 1e-9 && z <= z1 + 1e-9;
            nf += f;
            ninv += planes * (per_block ? (f + fblk - 1) / fblk : f);
        }
        floor_s = time_r2c_batch(T, N * N) + time_fft({px, py}, 1, nf) + time_fft({px, py}, 1, ninv);
        floor_desc = "temporal FFT + " + std::to_string(nf) + " fwd + " + std::to_string(ninv) + " inv 2D FFTs " +
                     std::to_string(px) + "x" + std::to_string(py);
        if (v.info.contains("transient_fft_length")) {
            int ntr = v.info["transient_fft_length"].get<int>();
            floor_s += time_fft({ntr}, static_cast<int>(v.voxels() / v.nz()), static_cast<int>(v.nz()));
            floor_desc += " + " + std::to_string(v.voxels()) + " temporal inv FFTs of " + std::to_string(ntr);
        }
    } else {
        floor_desc = "none (no FFT)";
    }
    if (sections > 1) method += "(sections=" + std::to_string(sections) + ")";
    if (fblock > 0) method += "(frequency_block=" + std::to_string(fblock) + ")";
    if (method == "fbp") method += "(" + filter + ")";
    if (frames > 0) method += "(frames=" + std::to_string(frames) + ")";
    if (scan != "confocal") method += "(" + scan + ")";
    if (direct) method += "(direct)";
    if (!read_from.empty()) method += c.resident() ? "(file)" : "(streamed)";
    if (max_memory_gib > 0) method += "(max_memory=" + std::to_string(max_memory_gib).substr(0, 5) + ")";
    std::printf("%s,%zu,%zu,%zu,%.4f,%.0f,%.0f,%.4f,%s,%.2f,%zu,%.4f\n", method.c_str(), n, n, bins, secs, peak,
                capture_bytes, floor_s, floor_desc.c_str(), err, v.voxels(), plan_s);
    return 0;
}
