// The RSD driver: one setup for every camera (scan checks, the wall lattice, the volume, the pulse,
// depth sections, the padded plane, a memory plan), then one of two strategies over sections,
// laser points and frequency blocks:
//  - the confocal time-gated camera sums its frequencies in the spectral domain (rsd_synthesis.h)
//    and inverts one plane at a time;
//  - every other camera receives the field per (frequency, plane) from the field propagator
//    (rsd_fields.h) and accumulates it its own way (field_cameras.h).
// Both use the band-limited transfer function of rsd_spectral.h; perspective output grids come
// from the scaled inverse transform.
#include "recon/rsd/rsd_driver.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <algorithm>
#include <cmath>
#include <functional>

#include "core/capture_stream.h"
#include "core/error.h"
#include "core/format.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"
#include "core/units.h"
#include "recon/background.h"
#include "recon/rsd/field_cameras.h"
#include "recon/rsd/phasor.h"
#include "recon/rsd/phasor_bp.h"
#include "recon/rsd/rsd_fields.h"
#include "recon/rsd/rsd_plan.h"
#include "recon/rsd/rsd_spectral.h"
#include "recon/rsd/rsd_synthesis.h"

namespace nlos::recon {

namespace {

// The wall lattice: sensor point (ix, iy) at local (x0 + ix dx, y0 + iy dy), checked regular and planar.
struct Lattice {
    std::size_t nx = 0, ny = 0;
    double x0 = 0, y0 = 0, dx = 0, dy = 0;
    bool flip_x = false, flip_y = false;  // the grid runs against the frame's axes
};

Lattice wall_lattice(const Capture& c, const WallFrame& f, const std::string& method) {
    const WallGrid& g = c.sensor_grid;
    Lattice L;
    L.nx = g.nx();
    L.ny = g.ny();
    if (L.nx < 2 || L.ny < 2)
        throw InputError("sensor_grid_xyz", "method '" + method + "' needs at least 2 x 2 sensor points");
    Vec3 p00 = f.to_local(g.xyz[0]);
    double dx = (f.to_local(g.xyz[(L.nx - 1) * L.ny]).x - p00.x) / (L.nx - 1.0);
    double dy = (f.to_local(g.xyz[L.ny - 1]).y - p00.y) / (L.ny - 1.0);
    double tol = 1e-3 * std::min(std::abs(dx), std::abs(dy));
    if (!(tol > 0)) throw InputError("sensor_grid_xyz", "the sensor grid's spacing is zero");
    for (std::size_t ix = 0; ix < L.nx; ++ix)
        for (std::size_t iy = 0; iy < L.ny; ++iy) {
            Vec3 l = f.to_local(g.xyz[ix * L.ny + iy]);
            if (std::abs(l.x - (p00.x + ix * dx)) > tol || std::abs(l.y - (p00.y + iy * dy)) > tol ||
                std::abs(l.z) > tol)
                throw InputError("sensor_grid_xyz",
                                 "method '" + method + "' needs a planar, regular sensor grid; point (" +
                                     std::to_string(ix) + ", " + std::to_string(iy) + ") is off the lattice");
        }
    L.flip_x = dx < 0;
    L.flip_y = dy < 0;
    L.dx = std::abs(dx);
    L.dy = std::abs(dy);
    L.x0 = L.flip_x ? p00.x + (L.nx - 1) * dx : p00.x;
    L.y0 = L.flip_y ? p00.y + (L.ny - 1) * dy : p00.y;
    return L;
}

void flip_wavefronts(Wavefronts& w, const Lattice& L) {
    if (!L.flip_x && !L.flip_y) return;
    std::vector<cfloat> row(w.npoints);
    for (std::size_t f = 0; f < w.band.size(); ++f) {
        cfloat* d = &w.data[f * w.npoints];
        for (std::size_t ix = 0; ix < L.nx; ++ix)
            for (std::size_t iy = 0; iy < L.ny; ++iy)
                row[(L.flip_x ? L.nx - 1 - ix : ix) * L.ny + (L.flip_y ? L.ny - 1 - iy : iy)] = d[ix * L.ny + iy];
        std::copy(row.begin(), row.end(), d);
    }
}

long lattice_offset(double out0, double in0, double d, const char* axis, const std::string& method) {
    double o = (out0 - in0) / d;
    long r = std::lround(o);
    if (std::abs(o - r) > 1e-3)
        throw InputError(std::string("--") + axis + "-min",
                         "method '" + method + "' computes on the wall lattice: the volume's " + axis +
                             " samples must fall on it (offset " + std::to_string(o) +
                             " samples); use rsd-perspective for other output grids");
    return r;
}

void check_scan(const Capture& c, const std::string& method, const RsdOptions& o) {
    const std::string scan = to_string(c.scan_kind());
    const HFormat hf = c.h_format;
    if (!is_grid_format(hf) || c.sensor_grid.format != GridFormat::X_Y_3)
        throw InputError("--method", "method '" + method + "' cannot handle " + to_string(hf) + " (" + scan +
                                         ") captures: it needs a regular X_Y_3 sensor grid");
    if (c.scan_kind() == ScanKind::PairedNonConfocal)
        throw InputError("--method", "method '" + method + "' cannot handle paired non-confocal scans (" +
                                         to_string(hf) + "): laser points must equal sensor points, or be one point");
    if (o.camera == RsdCamera::Transient && (c.is_exhaustive() || is_fourier(hf)))
        throw InputError("--method", "method '" + method + "' cannot handle " + scan + " " + to_string(hf) +
                                         " captures: the transient camera needs a confocal or single-laser "
                                         "time-domain capture (one virtual source, a time axis)");
}

// Everything resolved before any heavy work.
struct Setup {
    std::string method, scan;
    bool confocal = false, summed = false;  // summed: the confocal gated camera (spectral sum)
    double kfactor = 1;
    PhasorPulse pulse;
    WallFrame frame;
    Lattice L;
    Grid3 grid;
    bool auto_dz = false;
    std::size_t nxo = 0, nyo = 0, nz = 0, nsec = 1, nsrc = 1, frames = 1, n_tr = 0, threads = 1;
    double vox = 0;
    std::vector<double> scale;
    std::vector<std::size_t> frame_bins;
    std::vector<TimeWindow> windows;  // per (section, source): index s * nsrc + l
    std::unique_ptr<SpectralPlane> plane;
    std::unique_ptr<PlaneOutput> out;
    Background background;
    std::size_t za(std::size_t s) const { return s * nz / nsec; }
    std::size_t zb(std::size_t s) const { return (s + 1) * nz / nsec; }
    std::size_t nout() const { return nxo * nyo; }
};

// Lateral axes on the wall lattice by default; depth step max(wall spacing, lambda_c / 4): the
// depth resolution is the pulse's length (confocal FWHM 1.18 sigma = 0.2 cycles lambda_c), so
// lambda_c / 4 still gives >= 3 samples per FWHM at the default 4 cycles.
void resolve_grid(const Capture& c, const Params& p, const RsdOptions& o, Setup& s) {
    s.frame = wall_frame_of(c.sensor_grid);
    s.L = wall_lattice(c, s.frame, s.method);
    const Lattice& L = s.L;
    VolumeSpec spec = p.volume;
    s.auto_dz = std::isnan(spec.voxel_z) && spec.nz == 0;
    if (s.auto_dz) spec.voxel_z = std::max(0.5 * (L.dx + L.dy), 0.25 * s.pulse.wavelength);
    s.grid = resolve_volume(c, spec);
    if (std::isnan(p.volume.voxel) && p.volume.nx == 0 && p.volume.ny == 0 && std::isnan(p.volume.x_min) &&
        std::isnan(p.volume.x_max) && std::isnan(p.volume.y_min) && std::isnan(p.volume.y_max)) {
        s.grid.x = linspace(L.x0, L.x0 + (L.nx - 1) * L.dx, L.nx);  // exactly the lattice (dx may differ from dy)
        s.grid.y = linspace(L.y0, L.y0 + (L.ny - 1) * L.dy, L.ny);
    }
    s.nxo = s.grid.x.size();
    s.nyo = s.grid.y.size();
    s.nz = s.grid.z.size();
    s.vox = s.nxo > 1 ? s.grid.x[1] - s.grid.x[0] : L.dx;
    // Per-plane lateral scale (perspective): spacing grows linearly in depth to voxel / alpha.
    s.scale.assign(s.nz, 1.0);
    if (o.perspective) {
        if (!(p.perspective_alpha > 0) || !std::isfinite(p.perspective_alpha))
            throw InputError("--perspective-alpha", "must be a positive number");
        for (std::size_t iz = 0; iz < s.nz; ++iz) {
            double u = s.nz > 1 ? (s.grid.z[iz] - s.grid.z[0]) / (s.grid.z.back() - s.grid.z[0]) : 0.0;
            s.scale[iz] = 1.0 + (1.0 / p.perspective_alpha - 1.0) * u;
        }
    }
}

// The padded plane and the output transform: equal sampling on the wall lattice, or the
// perspective grid (spacing voxel * scale(z) about the centre sample) through the scaled inverse.
void make_planes(const RsdOptions& o, Setup& s) {
    const Lattice& L = s.L;
    const Grid3& grid = s.grid;
    if (!o.perspective) {
        double vy = s.nyo > 1 ? grid.y[1] - grid.y[0] : L.dy;
        if ((s.nxo > 1 && std::abs(s.vox - L.dx) > 1e-3 * L.dx) || (s.nyo > 1 && std::abs(vy - L.dy) > 1e-3 * L.dy))
            throw InputError("--voxel", "method '" + s.method +
                                            "' computes on the wall lattice: the lateral voxel must "
                                            "equal the wall spacing (" +
                                            std::to_string(L.dx) + " x " + std::to_string(L.dy) +
                                            " m); use rsd-perspective for other spacings");
        PlaneGeometry g;
        g.nx_in = L.nx;
        g.ny_in = L.ny;
        g.nx_out = s.nxo;
        g.ny_out = s.nyo;
        g.ox = lattice_offset(grid.x[0], L.x0, L.dx, "x", s.method);
        g.oy = lattice_offset(grid.y[0], L.y0, L.dy, "y", s.method);
        g.dx = L.dx;
        g.dy = L.dy;
        s.plane = std::make_unique<SpectralPlane>(SpectralPlane::equal(g, o.kernel));
        s.out = make_equal_output(*s.plane, g);
        return;
    }
    // Plane coordinates: wall sample a at a dx. Output (i, j) of plane iz at c + (i - n/2) d_iz.
    const double cx = grid.x[s.nxo / 2] - L.x0, cy = grid.y[s.nyo / 2] - L.y0;
    const double dmax = s.vox * *std::max_element(s.scale.begin(), s.scale.end());
    OffsetWindow w;  // offsets between any output of any plane and any wall sample, half a sample wider
    w.lo_x = cx - (s.nxo / 2) * dmax - (L.nx - 1) * L.dx - 0.5 * L.dx;
    w.hi_x = cx + (s.nxo - 1 - s.nxo / 2) * dmax + 0.5 * L.dx;
    w.lo_y = cy - (s.nyo / 2) * dmax - (L.ny - 1) * L.dy - 0.5 * L.dy;
    w.hi_y = cy + (s.nyo - 1 - s.nyo / 2) * dmax + 0.5 * L.dy;
    // The padded period exceeds the window's width, so no offset of the window wraps onto another.
    auto period = [](double lo, double hi, double d) {
        return next_fast_size(static_cast<std::size_t>(std::ceil((hi - lo) / d)) + 2);
    };
    s.plane = std::make_unique<SpectralPlane>(L.nx, L.ny, L.dx, L.dy, period(w.lo_x, w.hi_x, L.dx),
                                              period(w.lo_y, w.hi_y, L.dy), w, o.kernel);
    std::vector<double> spacing(s.nz);
    for (std::size_t iz = 0; iz < s.nz; ++iz) spacing[iz] = s.vox * s.scale[iz];
    s.out = make_scaled_output(*s.plane, s.nxo, s.nyo, cx, cy, spacing);
}

// Depth sections: contiguous slabs, each with the time window its voxels can receive light from.
void resolve_windows(const Capture& c, const RsdOptions& o, Setup& s) {
    const Lattice& L = s.L;
    const Grid3& grid = s.grid;
    s.windows.assign(s.nsec * s.nsrc, TimeWindow{});
    if (o.camera == RsdCamera::Transient) return;
    for (std::size_t sec = 0; sec < s.nsec; ++sec)
        for (std::size_t l = 0; l < s.nsrc; ++l) {
            std::size_t a = s.za(sec), b = s.zb(sec) - 1;
            double smax = *std::max_element(s.scale.begin() + a, s.scale.begin() + b + 1);
            double hx = 0.5 * (grid.x.back() - grid.x.front()) * smax,
                   hy = 0.5 * (grid.y.back() - grid.y.front()) * smax;
            double mx = 0.5 * (grid.x.back() + grid.x.front()), my = 0.5 * (grid.y.back() + grid.y.front());
            auto lateral = [&](double px, double py) {  // farthest volume corner from a wall point
                return std::hypot(std::abs(px - mx) + hx, std::abs(py - my) + hy);
            };
            double dc = 0;
            for (double px : {L.x0, L.x0 + (L.nx - 1) * L.dx})
                for (double py : {L.y0, L.y0 + (L.ny - 1) * L.dy}) dc = std::max(dc, lateral(px, py));
            double zlo = grid.z[a], zhi = grid.z[b], margin = 8 * s.pulse.sigma;
            double far_c = std::hypot(zhi, dc);
            TimeWindow& w = s.windows[sec * s.nsrc + l];
            w.lo = 2 * zlo - margin;
            if (s.confocal) {
                w.hi = 2 * far_c + margin;
            } else {
                Vec3 xl = s.frame.to_local(source_position(c, l));
                w.hi = std::hypot(zhi - xl.z, lateral(xl.x, xl.y)) + far_c + margin;
            }
        }
}

Setup make_setup(const Capture& c, const Params& p, const RsdOptions& o) {
    Setup s;
    s.method = p.method;
    s.scan = to_string(c.scan_kind());
    check_scan(c, s.method, o);
    s.confocal = c.is_confocal();
    s.summed = o.camera == RsdCamera::Gated && s.confocal;
    s.kfactor = s.confocal ? 2.0 : 1.0;
    s.background = estimate_background(c, p.background);
    s.pulse = make_pulse(c, p, s.background.gain_peak);
    resolve_grid(c, p, o, s);
    if (p.sections < 1 || static_cast<std::size_t>(p.sections) > s.nz)
        throw InputError("--sections", "must lie in [1, number of depth planes = " + std::to_string(s.nz) + "]");
    if (p.frequency_block < 0) throw InputError("--frequency-block", "must be >= 0 (0: all frequencies at once)");
    s.nsec = static_cast<std::size_t>(p.sections);
    s.nsrc = source_count(c);
    s.threads = thread_slots();
    if (o.camera == RsdCamera::Transient) {
        s.frames = p.frames > 0 ? std::min<std::size_t>(static_cast<std::size_t>(p.frames), c.nt()) : c.nt();
        for (std::size_t i = 0; i < s.frames; ++i) s.frame_bins.push_back(i * c.nt() / s.frames);
        s.n_tr = next_fast_size(c.nt() + static_cast<std::size_t>(std::ceil(6.0 * s.pulse.sigma / c.delta_t)));
    }
    resolve_windows(c, o, s);
    return s;
}

// The memory plan (recon/rsd/rsd_plan.h) of a setup and its bands; refuses when nothing fits.
MemoryPlan make_plan(const Capture& c, const Params& p, const RsdOptions& o, const Setup& s,
                     const std::vector<SpectralBand>& bands) {
    std::size_t nf_max = 0, sec_max = 0;
    for (std::size_t i = 0; i < bands.size(); ++i)
        if (bands[i].size() > nf_max) nf_max = bands[i].size(), sec_max = i;
    RsdPlanShape shape;
    shape.summed = s.summed;
    shape.camera = o.camera;
    shape.needs_accumulator_anyway = s.nsrc > 1;
    shape.threads = s.threads;
    shape.frames = s.frames;
    shape.nout = s.nout();
    shape.nz = s.nz;
    shape.nyo = s.nyo;
    shape.n_tr = s.n_tr;
    shape.plane_pixels = s.plane->plane();
    shape.wall_points = c.sensor_grid.size();
    shape.nf_max = nf_max;
    for (std::size_t sec = 0; sec < s.nsec; ++sec) shape.sec_planes = std::max(shape.sec_planes, s.zb(sec) - s.za(sec));
    // A streamed capture's tiles: two (one read ahead) of the window's bins of about kStreamTileBytes
    // of points, or all of them.
    shape.tile_bytes = c.resident() ? 0.0 : 2 * std::min(kStreamTileBytes, 4.0 * c.nt() * c.sensor_grid.size());
    // The spectra kept for a block: the engine's layout for the largest section's last block, whose
    // higher frequencies keep the most pixels (the propagating disk |kappa| < k grows with k; cheap:
    // no data).
    shape.engine = [&](std::size_t fblock, std::size_t run, double& kept, double& per_thread) {
        const SpectralBand& b = bands[sec_max];
        std::vector<double> omega(b.omega.end() - std::min(fblock, b.size()), b.omega.end());
        if (s.summed) {
            GatedSynthesis syn(*s.plane, omega, s.kfactor);
            kept = syn.store_bytes();
            per_thread = s.out->work_bytes() + 8.0 * s.nout() + 4.0 * 2 * GatedSynthesis::kLanes * run;
        } else {
            FieldPropagator fp(*s.plane, *s.out, omega, s.kfactor, s.grid.z[0], 1.0, s.nz);
            kept = fp.state_bytes();
            per_thread = fp.work_bytes();
        }
    };
    const double available = available_memory_bytes();
    const double budget = p.max_memory_bytes > 0 ? std::min(p.max_memory_bytes, available) : available;
    MemoryPlan mp = plan_memory(shape, budget, p.frequency_block, p.max_memory_bytes > 0);
    if (mp.fits) return mp;
    const std::string shape_text = std::to_string(s.nxo) + " x " + std::to_string(s.nyo) + " x " + std::to_string(s.nz);
    if (p.max_memory_bytes > 0 && mp.bytes > p.max_memory_bytes)
        throw InputError("--max-memory", "method '" + s.method + "' needs " + format_bytes(mp.bytes) + " for a " +
                                             shape_text + " volume, above the limit of " +
                                             format_bytes(p.max_memory_bytes));
    if (o.camera == RsdCamera::Transient)
        check_fits_in_memory(mp.bytes, "--frames",
                             "method '" + s.method + "' writing " + std::to_string(s.frames) + " frames of a " +
                                 shape_text + " volume (ask for fewer --frames)");
    else
        check_fits_in_memory(mp.bytes, "--volume", "method '" + s.method + "' on a " + shape_text + " volume");
    return mp;
}

// What a block of frequencies of one section runs on: the plan, the volume or its accumulator, the
// camera, and the buffers kept between blocks.
struct RunState {
    const Capture& c;
    Setup& s;
    const MemoryPlan& mp;
    Volume& v;
    ComplexAccumulator* acc;  // the summed camera's complex accumulator, or null
    FieldCamera* camera;      // the field cameras' accumulation (null for the summed camera)
    Progress& progress;
    FftBuffer& C;  // the summed camera's run of spectral planes
    tbb::enumerable_thread_specific<std::vector<cfloat>>& fields;
    tbb::enumerable_thread_specific<std::unique_ptr<PlaneOutput::Work>>& outs;
    std::size_t nout, nz;
    double dz;
    // The float volume is allocated once the first spectra are kept and their wavefronts freed.
    void allocate_volume() {
        if (!mp.accumulate && v.data.empty()) v.allocate();
    }
};

// The summed (gated) camera's block: the gated synthesis of planes za..zb-1 (the first at depth zs),
// each plane's field's magnitude written or accumulated. W holds the block's wavefronts, or, with
// several wavefront passes, the first part's: `next(first, end)` makes the part [first, end) of the
// block, and each part is freed once its spectra are kept.
void run_summed_block(RunState& r, Wavefronts& W, const std::vector<double>& omega, std::size_t za, std::size_t zb,
                      double zs, const std::function<Wavefronts(std::size_t, std::size_t)>& next) {
    GatedSynthesis syn(*r.s.plane, omega, r.s.kfactor);
    const std::size_t part = W.band.size();
    syn.load(W);
    W = Wavefronts();
    for (std::size_t first = part; first < omega.size(); first += part) {
        Wavefronts Wp = next(first, std::min(omega.size(), first + part));
        syn.load(Wp, first);
    }
    r.allocate_volume();
    // The run's spectral planes: made once and reused by every block (a fresh buffer
    // a block cost its page faults, 6 % of a 4-block run at 256^2).
    if (r.C.size() == 0) r.C = big_buffer(r.mp.run * r.s.plane->plane(), false);
    for (std::size_t ja = za; ja < zb; ja += r.mp.run) {
        const std::size_t jb = std::min(zb, ja + r.mp.run);
        syn.synthesize(zs, r.dz, ja - za, jb - za, r.C.data());
        tbb::parallel_for(ja, jb, [&](std::size_t iz) {
            std::vector<cfloat>& u = r.fields.local();
            r.s.out->apply(iz, r.C.data() + (iz - ja) * r.s.plane->plane(), r.s.plane->mx(), u.data(), *r.outs.local());
            if (r.acc)
                r.acc->add(iz, u.data());
            else
                for (std::size_t q = 0; q < r.nout; ++q)
                    r.v.data[q * r.nz + iz] = std::sqrt(std::norm(u[q]));  // |u|, without hypot's care for overflow
            r.progress.advance();
        });
    }
}

// The field cameras' block: the fields of planes za..zb-1 (the first at depth zs) propagated one
// frequency at a time and handed to the camera (source l). Frees W once its state is loaded.
void run_field_block(RunState& r, Wavefronts& W, std::size_t l, std::size_t za, std::size_t zb, double zs) {
    FieldPropagator prop(*r.s.plane, *r.s.out, W.band.omega, r.s.kfactor, zs, r.dz, zb - za);
    prop.load(W);
    r.camera->set_run(W.band, W.quadrature, r.s.frame.to_local(source_position(r.c, l)));
    W = Wavefronts();
    r.allocate_volume();
    const std::size_t slots = FieldPropagator::slots();
    for (std::size_t ja = za; ja < zb; ja += r.mp.run) {
        const std::size_t jb = std::min(zb, ja + r.mp.run);
        r.camera->begin(ja, jb, slots);
        prop.run(ja - za, jb - za, [&](std::size_t f, std::size_t j, const cfloat* u, std::size_t slot) {
            r.camera->add(f, za + j, u, slot);
        });
        r.camera->finish(ja, jb);
        r.progress.advance(jb - ja);
    }
}

// The camera that accumulates the fields (none for the summed camera).
std::unique_ptr<FieldCamera> make_field_camera(const RsdOptions& o, const Setup& s, const MemoryPlan& mp, Volume& v,
                                               double tau0) {
    if (s.summed) return nullptr;
    CameraGrid cg;
    cg.nx = s.nxo;
    cg.ny = s.nyo;
    cg.nz = s.nz;
    cg.x = s.grid.x;
    cg.y = s.grid.y;
    cg.z = s.grid.z;
    cg.scale = s.scale;
    if (o.camera == RsdCamera::Gated) return make_gated_camera(cg, v, mp.accumulate);
    if (o.camera == RsdCamera::Photo) return make_photo_camera(cg, v);
    return make_transient_camera(cg, v, s.frame_bins, s.n_tr, tau0, s.confocal);
}

// Records in v.info everything the run used (sec_info: each section's depths, window, frequencies, bins).
void record_volume_info(Volume& v, const Capture& c, const Params& p, const RsdOptions& o, const Setup& s,
                        const MemoryPlan& mp, const nlohmann::json& sec_info) {
    const char* cam = o.camera == RsdCamera::Gated   ? "time-gated (focused)"
                      : o.camera == RsdCamera::Photo ? "photography"
                                                     : "transient";
    v.info["camera"] = cam;
    v.info["kernel"] = o.kernel == KernelKind::Rsd ? "rsd" : "fresnel";
    v.info["solver"] =
        std::string(o.perspective ? "fractional sampling (Eq. 3.7-3.10), scaled inverse DFT in chirp form"
                                  : "equal sampling (Eq. 3.5-3.6)") +
        ", band-limited angular-spectrum transfer function";
    v.info["engine"] = s.summed ? "spectral sum over frequencies per pixel, one inverse transform per plane"
                                : "field per frequency and plane, one pruned inverse transform each";
    v.info["scan"] = s.scan;
    v.info["value"] = o.camera == RsdCamera::Photo ? "sum over frequencies of |P_F|^2" : "|P| (magnitude, not squared)";
    if (s.confocal)
        v.info["confocal_model"] = "RSD with doubled distances (Eq. 2.20), gate t = 0";
    else if (c.is_exhaustive())
        v.info["exhaustive_model"] = "coherent sum over laser points of each sub-capture's gated field";
    else
        v.info["gate"] = "t = |x_v - x_ls| (Eq. 2.16)";
    v.info["wavelength"] = s.pulse.wavelength;
    v.info["wavelength_auto"] = std::isnan(p.wavelength);
    v.info["wavelength_undersampled"] = s.pulse.undersampled;
    if (s.pulse.noise_factor != 1)
        v.info["wavelength_noise_factor"] = {{"factor", s.pulse.noise_factor},
                                             {"gain_peak", s.background.gain_peak},
                                             {"rule", "x (1 + 0.5 clamp((0.2 - gain_peak) / 0.1, 0, 1))"}};
    if (s.pulse.limited_by_bin_width)
        v.info["wavelength_limited_by"] = "bin width (4x the wall spacing is too short for it)";
    v.info["cycles"] = s.pulse.cycles;
    v.info["sigma"] = s.pulse.sigma;
    v.info["spectrum_threshold"] = p.spectrum_threshold;
    v.info["frequencies"] = mp.nf_max;
    v.info["frequency_block"] = mp.fblock;
    v.info["frequency_blocks"] = mp.nblocks;
    v.info["planes_per_run"] = mp.run;
    v.info["padded_grid"] = {s.plane->mx(), s.plane->my()};
    v.info["sections"] = sec_info;
    v.info["depth_step_auto"] = s.auto_dz;
    v.info["voxel"] = {s.vox, s.nyo > 1 ? s.grid.y[1] - s.grid.y[0] : s.L.dy,
                       s.nz > 1 ? s.grid.z[1] - s.grid.z[0] : 0.0};
    v.info["time_convention"] = "H_F = sum H exp(-i Omega t); kernel exp(+i k r)/r";
    v.info["band_limit"] =
        "terms kept where the stationary offset z kappa / kz lies on the kernel's window (rsd_spectral.h)";
    if (o.perspective) {
        v.info["perspective_alpha"] = p.perspective_alpha;
        v.info["perspective"] = {{"axes",
                                  "x, y are the nearest plane's; plane iz has x_iz[i] = x[nx/2] + "
                                  "(x[i] - x[nx/2]) * scale[iz], likewise y"},
                                 {"scale", s.scale}};
    }
    if (o.camera == RsdCamera::Transient) {
        v.info["frames"] = s.frames;
        v.info["transient_fft_length"] = s.n_tr;
        v.info["t_axis"] = s.confocal ? "round-trip path of a planar virtual pulse (frame t shows depth t/2 in focus)"
                                      : "path from the virtual source at the laser point";
    }
    v.info["background"] = s.background.info();
    v.info["threads"] = s.threads;
    v.info["peak_memory_estimate_bytes"] = mp.bytes;
    v.info["memory_plan"] = mp.info();
}

Volume run_rsd_impl(const Capture& c, const Params& p, const RsdOptions& o) {
    Setup s = make_setup(c, p, o);
    make_planes(o, s);
    const std::size_t nout = s.nout(), nz = s.nz, nsrc = s.nsrc, nsec = s.nsec;

    // Bands per section (and source): the largest sets the estimates.
    std::vector<SpectralBand> bands(nsec * nsrc);
    for (std::size_t i = 0; i < bands.size(); ++i)
        bands[i] = capture_band(c, s.pulse, p.spectrum_threshold, s.windows[i]);
    const MemoryPlan mp = make_plan(c, p, o, s, bands);

    Volume v = make_volume(s.grid, p);
    double tau0 = c.t_start + 0.5 * c.delta_t;
    if (o.camera == RsdCamera::Transient)
        for (std::size_t i = 0; i < s.frames; ++i) v.t.push_back(tau0 + s.frame_bins[i] * c.delta_t);
    // The float volume is allocated once the first spectra are kept and their wavefronts freed; a
    // complex accumulator (the volume and its imaginary parts) from the start.
    std::unique_ptr<ComplexAccumulator> acc;
    if (mp.accumulate && s.summed) acc = std::make_unique<ComplexAccumulator>(v, nout, nz);

    std::unique_ptr<FieldCamera> camera = make_field_camera(o, s, mp, v, tau0);

    FftBuffer C;  // the summed camera's run of spectral planes
    const double dz = nz > 1 ? s.grid.z[1] - s.grid.z[0] : 1.0;
    Progress progress(s.method, nz * nsrc * mp.nblocks, p.quiet);
    nlohmann::json sec_info = nlohmann::json::array();
    tbb::enumerable_thread_specific<std::vector<cfloat>> fields([&] { return std::vector<cfloat>(nout); });
    tbb::enumerable_thread_specific<std::unique_ptr<PlaneOutput::Work>> outs([&] { return s.out->make_work(); });
    RunState r{c, s, mp, v, acc.get(), camera.get(), progress, C, fields, outs, nout, nz, dz};
    for (std::size_t sec = 0; sec < nsec; ++sec) {
        const std::size_t za = s.za(sec), zb = s.zb(sec);
        for (std::size_t l = 0; l < nsrc; ++l) {
            const TimeWindow& win = s.windows[sec * nsrc + l];
            const std::size_t nf_all = bands[sec * nsrc + l].size();
            for (std::size_t fb0 = 0; fb0 < std::max<std::size_t>(nf_all, 1); fb0 += mp.fblock) {
                // Frequencies [fb0 + a, fb0 + b) of this section's band.
                auto wavefronts = [&](std::size_t a, std::size_t b) {
                    Wavefronts w = make_wavefronts(c, l, s.pulse, p.spectrum_threshold, win, fb0 + a, fb0 + b,
                                                   &s.background.floor, s.background.floor_from);
                    flip_wavefronts(w, s.L);
                    return w;
                };
                const std::size_t nfb = std::min(mp.fblock, nf_all - std::min(nf_all, fb0));
                const std::size_t part = s.summed ? (nfb + mp.passes - 1) / mp.passes : mp.fblock;
                Wavefronts W = wavefronts(0, std::max<std::size_t>(part, 1));
                if (l == 0 && fb0 == 0)
                    sec_info.push_back({{"z", {s.grid.z[za], s.grid.z[zb - 1]}},
                                        {"window",
                                         {std::isfinite(win.lo) ? win.lo : c.t_start,
                                          std::isfinite(win.hi) ? win.hi : c.t_start + c.nt() * c.delta_t}},
                                        {"frequencies", nf_all},
                                        {"bins", W.bins_used}});
                const double zs = s.grid.z[za];
                if (s.summed) {
                    const std::vector<double>& om = bands[sec * nsrc + l].omega;
                    const std::vector<double> omega(om.begin() + std::min(om.size(), fb0),
                                                    om.begin() + std::min(om.size(), fb0 + mp.fblock));
                    run_summed_block(r, W, omega.empty() ? W.band.omega : omega, za, zb, zs, wavefronts);
                } else {
                    run_field_block(r, W, l, za, zb, zs);
                }
            }
        }
    }
    progress.finish();
    if (camera) camera->complete();
    if (acc) {
        outs.clear();
        acc->finish();
    }

    record_volume_info(v, c, p, o, s, mp, sec_info);
    return v;  // run_time_s: recorded by the method table (recon/registry.cpp)
}

}  // namespace

Volume run_rsd(const Capture& c, const Params& p, const RsdOptions& o) {
    const ThreadLimit limit(p.threads);  // p.threads checked by the method table (registry.cpp)
    // Off the lattice (lists, irregular or non-planar walls, paired spots), or with --direct: the
    // same camera summed directly over the measured points (recon/rsd/phasor_bp.h).
    const std::string off = off_lattice_reason(c);
    if (!off.empty() || p.direct) {
        const bool gated_rsd = o.camera == RsdCamera::Gated && o.kernel == KernelKind::Rsd && !o.perspective;
        if (!gated_rsd)
            throw InputError(
                "--method",
                "method '" + p.method + "' needs a capture on a regular planar sensor lattice" +
                    (off.empty() ? std::string(" (it has no --direct form)") : "; this capture is not: " + off) +
                    ". --method rsd reconstructs any geometry (phasor-field "
                    "backprojection), as does fbp");
        if (is_fourier(c.h_format) && c.is_exhaustive())
            throw InputError("--method", "method '" + p.method +
                                             "' off the lattice needs a time-domain or "
                                             "confocal / single-laser / paired Fourier-domain capture");
        if (!c.resident()) {
            const Capture whole = resident_capture(c);
            return limit.run([&] { return phasor_backproject(whole, p, off); });
        }
        return limit.run([&] { return phasor_backproject(c, p, off); });
    }
    return limit.run([&] { return run_rsd_impl(c, p, o); });
}

}  // namespace nlos::recon
