#include "recon/rsd_camera.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "core/units.h"
#include "recon/phasor.h"
#include "recon/rsd_engine.h"
#include "recon/rsd_simd.h"

namespace nlos::recon {

namespace {

std::string scan_name(const Capture& c) {
    if (c.is_confocal()) return "confocal";
    if (c.is_exhaustive()) return "exhaustive";
    if (c.laser_grid.size() == 1) return "single-laser";
    return "paired non-confocal";
}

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
                throw InputError("sensor_grid_xyz", "method '" + method +
                                                        "' needs a planar, regular sensor grid; point (" +
                                                        std::to_string(ix) + ", " + std::to_string(iy) +
                                                        ") is off the lattice");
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

// Per-thread camera scratch.
struct CamWork {
    std::vector<cfloat> field, A, T;
    std::vector<float> I;
    std::vector<std::complex<double>> gate, gstep;
    std::vector<double> tv;
    FftBuffer tb;
};

Volume run_rsd_impl(const Capture& c, const Params& p, const RsdOptions& o) {
    Timer timer;
    const std::string& method = p.method;
    const std::string scan = scan_name(c);
    const HFormat hf = c.h_format;
    bool grid_format = hf == HFormat::T_Sx_Sy || hf == HFormat::F_Sx_Sy || hf == HFormat::T_Lx_Ly_Sx_Sy ||
                       hf == HFormat::F_Lx_Ly_Sx_Sy;
    if (!grid_format || c.sensor_grid.format != GridFormat::X_Y_3)
        throw InputError("--method", "method '" + method + "' cannot handle " + to_string(hf) + " (" + scan +
                                         ") captures: it needs a regular X_Y_3 sensor grid");
    if (scan == "paired non-confocal")
        throw InputError("--method", "method '" + method + "' cannot handle paired non-confocal scans (" +
                                         to_string(hf) + "): laser points must equal sensor points, or be one point");
    if (o.camera == RsdCamera::Transient && (c.is_exhaustive() || is_fourier(hf)))
        throw InputError("--method", "method '" + method + "' cannot handle " + scan + " " + to_string(hf) +
                                         " captures: the transient camera needs a confocal or single-laser "
                                         "time-domain capture (one virtual source, a time axis)");
    const bool confocal = c.is_confocal();
    const double kfactor = confocal ? 2.0 : 1.0;
    const PhasorPulse pulse = make_pulse(c, p);

    // Volume: lateral axes on the wall lattice by default; depth step max(wall spacing, lambda_c / 4):
    // the depth resolution is the pulse's length (confocal FWHM 1.18 sigma = 0.2 cycles lambda_c),
    // so lambda_c / 4 still gives >= 3 samples per FWHM at the default 4 cycles.
    WallFrame frame = wall_frame_of(c.sensor_grid);
    Lattice L = wall_lattice(c, frame, method);
    VolumeSpec spec = p.volume;
    bool auto_dz = std::isnan(spec.voxel_z) && spec.nz == 0;
    if (auto_dz) spec.voxel_z = std::max(0.5 * (L.dx + L.dy), 0.25 * pulse.wavelength);
    Grid3 grid = resolve_volume(c, spec);
    if (std::isnan(p.volume.voxel) && p.volume.nx == 0 && p.volume.ny == 0 && std::isnan(p.volume.x_min) &&
        std::isnan(p.volume.x_max) && std::isnan(p.volume.y_min) && std::isnan(p.volume.y_max)) {
        grid.x = linspace(L.x0, L.x0 + (L.nx - 1) * L.dx, L.nx);  // exactly the lattice (dx may differ from dy)
        grid.y = linspace(L.y0, L.y0 + (L.ny - 1) * L.dy, L.ny);
    }
    const std::size_t nxo = grid.x.size(), nyo = grid.y.size(), nz = grid.z.size(), nout = nxo * nyo;
    const double vox = nxo > 1 ? grid.x[1] - grid.x[0] : L.dx;

    // Per-plane lateral scale (perspective): spacing grows linearly in depth to voxel / alpha.
    std::vector<double> scale(nz, 1.0);
    if (o.perspective) {
        if (!(p.perspective_alpha > 0) || !std::isfinite(p.perspective_alpha))
            throw InputError("--perspective-alpha", "must be a positive number");
        for (std::size_t iz = 0; iz < nz; ++iz) {
            double u = nz > 1 ? (grid.z[iz] - grid.z[0]) / (grid.z.back() - grid.z[0]) : 0.0;
            scale[iz] = 1.0 + (1.0 / p.perspective_alpha - 1.0) * u;
        }
    }
    std::unique_ptr<PlaneEngine> engine;
    const std::size_t batch = 8;
    if (o.perspective) {
        PerspectiveGeometry g;
        g.nx_in = L.nx; g.ny_in = L.ny; g.nx_out = nxo; g.ny_out = nyo;
        g.dx_in = L.dx; g.dy_in = L.dy; g.voxel = vox;
        g.cx = grid.x[nxo / 2] - (L.x0 + (L.nx / 2) * L.dx);
        g.cy = grid.y[nyo / 2] - (L.y0 + (L.ny / 2) * L.dy);
        g.min_scale = *std::min_element(scale.begin(), scale.end());
        g.max_scale = *std::max_element(scale.begin(), scale.end());
        engine = make_perspective_engine(g, o.kernel, batch);
    } else {
        double vy = nyo > 1 ? grid.y[1] - grid.y[0] : L.dy;
        if ((nxo > 1 && std::abs(vox - L.dx) > 1e-3 * L.dx) || (nyo > 1 && std::abs(vy - L.dy) > 1e-3 * L.dy))
            throw InputError("--voxel", "method '" + method + "' computes on the wall lattice: the lateral voxel must "
                                        "equal the wall spacing (" + std::to_string(L.dx) + " x " +
                                        std::to_string(L.dy) + " m); use rsd-perspective for other spacings");
        PlaneGeometry g;
        g.nx_in = L.nx; g.ny_in = L.ny; g.nx_out = nxo; g.ny_out = nyo;
        g.ox = lattice_offset(grid.x[0], L.x0, L.dx, "x", method);
        g.oy = lattice_offset(grid.y[0], L.y0, L.dy, "y", method);
        g.dx = L.dx; g.dy = L.dy;
        engine = make_rsd_engine(g, o.kernel, batch);
    }

    // Depth sections: contiguous slabs, each with the time window its voxels can receive light from.
    if (p.sections < 1 || static_cast<std::size_t>(p.sections) > nz)
        throw InputError("--sections", "must lie in [1, number of depth planes = " + std::to_string(nz) + "]");
    const std::size_t nsec = static_cast<std::size_t>(p.sections), nsrc = source_count(c);
    auto window = [&](std::size_t s, std::size_t l) {
        TimeWindow w;
        if (o.camera == RsdCamera::Transient) return w;
        std::size_t a = s * nz / nsec, b = (s + 1) * nz / nsec - 1;
        double smax = *std::max_element(scale.begin() + a, scale.begin() + b + 1);
        double hx = 0.5 * (grid.x.back() - grid.x.front()) * smax, hy = 0.5 * (grid.y.back() - grid.y.front()) * smax;
        double mx = 0.5 * (grid.x.back() + grid.x.front()), my = 0.5 * (grid.y.back() + grid.y.front());
        auto lateral = [&](double px, double py) {  // farthest volume corner from a wall point
            return std::hypot(std::abs(px - mx) + hx, std::abs(py - my) + hy);
        };
        double dc = 0;
        for (double px : {L.x0, L.x0 + (L.nx - 1) * L.dx})
            for (double py : {L.y0, L.y0 + (L.ny - 1) * L.dy}) dc = std::max(dc, lateral(px, py));
        double za = grid.z[a], zb = grid.z[b], margin = 8 * pulse.sigma;
        double far_c = std::hypot(zb, dc);
        if (confocal) {
            w.lo = 2 * za - margin;
            w.hi = 2 * far_c + margin;
        } else {
            Vec3 xl = frame.to_local(source_position(c, l));
            double far_l = std::hypot(zb - xl.z, lateral(xl.x, xl.y));
            w.lo = 2 * za - margin;
            w.hi = far_l + far_c + margin;
        }
        return w;
    };

    // Memory before heavy work.
    const std::size_t nf_max = count_band(c, pulse, p.spectrum_threshold);
    // Frequency blocks: the gated and photography cameras are sums over frequencies, so they can
    // propagate a block of frequencies at a time (holding that block's padded spectra only); the
    // gated camera then sums its complex field over blocks before the magnitude.
    if (p.frequency_block < 0) throw InputError("--frequency-block", "must be >= 0 (0: all frequencies at once)");
    const std::size_t fblock = (o.camera == RsdCamera::Transient || p.frequency_block == 0 || nf_max == 0)
                                   ? std::max<std::size_t>(nf_max, 1)
                                   : std::min<std::size_t>(nf_max, static_cast<std::size_t>(p.frequency_block));
    const std::size_t nblocks = (std::max<std::size_t>(nf_max, 1) + fblock - 1) / fblock;
    const bool accumulate = o.camera == RsdCamera::Gated && (nsrc > 1 || nblocks > 1);
    // The confocal gated camera sums the spectra over frequencies before one inverse FFT per plane.
    const bool sum_first = o.camera == RsdCamera::Gated && confocal;
    // With several depth sections the complex accumulator spans one section at a time and the float
    // volume is filled section by section; with one, the volume is filled at the end instead.
    std::size_t sec_planes = 0;
    for (std::size_t s = 0; s < nsec; ++s) sec_planes = std::max(sec_planes, (s + 1) * nz / nsec - s * nz / nsec);
    const std::size_t acc_planes = accumulate ? (nsec > 1 ? sec_planes : nz) : 0;
    const std::size_t threads = static_cast<std::size_t>(tbb::this_task_arena::max_concurrency());
    std::size_t frames = 1, n_tr = 0;
    std::vector<std::size_t> frame_bins;
    if (o.camera == RsdCamera::Transient) {
        frames = p.frames > 0 ? std::min<std::size_t>(static_cast<std::size_t>(p.frames), c.nt()) : c.nt();
        for (std::size_t i = 0; i < frames; ++i) frame_bins.push_back(i * c.nt() / frames);
        n_tr = next_fast_size(c.nt() + static_cast<std::size_t>(std::ceil(6.0 * pulse.sigma / c.delta_t)));
    }
    double bytes = 8.0 * fblock * c.sensor_grid.size() + engine->loaded_bytes(fblock) + 4.0 * frames * nout * nz +
                   8.0 * nout * acc_planes +
                   threads * (engine->work_bytes(sum_first) + 56.0 * nout + 8.0 * nf_max * nout * (n_tr ? 1 : 0) +
                              8.0 * nyo * n_tr + 8.0 * 256 * (n_tr ? n_tr : 2 * c.nt()));
    if (p.max_memory_bytes > 0 && bytes > p.max_memory_bytes)
        throw InputError("--max-memory", "method '" + method + "' needs " + format_bytes(bytes) + " for a " +
                                             std::to_string(nxo) + " x " + std::to_string(nyo) + " x " +
                                             std::to_string(nz) + " volume, above the limit of " +
                                             format_bytes(p.max_memory_bytes));
    if (o.camera == RsdCamera::Transient)
        check_fits_in_memory(bytes, "--frames", "method '" + method + "' writing " + std::to_string(frames) +
                                                    " frames of a " + std::to_string(nxo) + " x " + std::to_string(nyo) +
                                                    " x " + std::to_string(nz) + " volume (ask for fewer --frames)");
    else
        check_fits_in_memory(bytes, "--volume", "method '" + method + "' on a " + std::to_string(nxo) + " x " +
                                                    std::to_string(nyo) + " x " + std::to_string(nz) + " volume");

    Volume v = make_volume(grid, p);
    // |accumulator| of planes [za, zb) into the float volume; the accumulator's first plane is cz0.
    auto fill_from_accumulator = [&](const std::vector<cfloat>& cvol, std::size_t za, std::size_t zb, std::size_t cz0) {
        for (std::size_t iz = za; iz < zb; ++iz)
            for (std::size_t q = 0; q < nout; ++q) v.data[q * nz + iz] = std::abs(cvol[(iz - cz0) * nout + q]);
    };
    double tau0 = c.t_start + 0.5 * c.delta_t;
    if (o.camera == RsdCamera::Transient)
        for (std::size_t i = 0; i < frames; ++i) v.t.push_back(tau0 + frame_bins[i] * c.delta_t);
    // With a complex accumulator the float volume is filled only at the end, after the propagation's
    // buffers are gone, so the two never peak together with them.
    if (!accumulate || nsec > 1) v.allocate();
    std::vector<cfloat> cvol(nout * acc_planes);

    tbb::enumerable_thread_specific<std::unique_ptr<EngineWork>> works([&] { return engine->make_work(sum_first); });
    tbb::enumerable_thread_specific<CamWork> cams([&] {
        CamWork w;
        w.field.resize(nout);
        w.A.resize(nout);
        w.I.resize(nout);
        w.gate.resize(nout);
        w.gstep.resize(nout);
        w.tv.resize(nout);
        if (n_tr) {
            w.T.resize(nf_max * nout);
            w.tb = FftBuffer(nyo * n_tr);
        }
        return w;
    });
    FftPlan tr_plan;
    if (n_tr) {
        FftBuffer proto(nyo * n_tr);
        tr_plan = FftPlan({static_cast<int>(n_tr)}, static_cast<int>(nyo), proto.data(), proto.data(), FFTW_BACKWARD,
                          kFftPolicy | kFftArraysFree, 1);
    }

    Progress progress(method, nz * nsrc * nblocks, p.quiet);
    nlohmann::json sec_info = nlohmann::json::array();
    std::size_t nf_used_max = 0;
    for (std::size_t s = 0; s < nsec; ++s) {
        const std::size_t za = s * nz / nsec, zb = (s + 1) * nz / nsec;
        const std::size_t cz0 = nsec > 1 ? za : 0;  // first plane the accumulator holds
        for (std::size_t l = 0; l < nsrc; ++l) {
            TimeWindow win = window(s, l);
            const std::size_t nf_all = count_band(c, pulse, p.spectrum_threshold, win);
            nf_used_max = std::max(nf_used_max, nf_all);
            Wavefronts W;  // one frequency block; lives until the next load (the engine keeps a reference)
            for (std::size_t fb0 = 0; fb0 < std::max<std::size_t>(nf_all, 1); fb0 += fblock) {
            W = make_wavefronts(c, l, pulse, p.spectrum_threshold, win, fb0, fb0 + fblock);
            flip_wavefronts(W, L);
            engine->load(W);
            const SpectralBand& band = W.band;
            const std::size_t nf = band.size();
            if (n_tr && (band.n_fft != n_tr || nf > nf_max)) throw Error("rsd-transient: unexpected FFT length");
            if (l == 0 && fb0 == 0)
                sec_info.push_back({{"z", {grid.z[za], grid.z[zb - 1]}},
                                    {"window", {std::isfinite(win.lo) ? win.lo : c.t_start,
                                                std::isfinite(win.hi) ? win.hi : c.t_start + c.nt() * c.delta_t}},
                                    {"frequencies", nf_all},
                                    {"bins", W.bins_used}});
            const Vec3 xl = frame.to_local(source_position(c, l));
            tbb::parallel_for(za, zb, [&](std::size_t iz) {
                EngineWork& ew = *works.local();
                CamWork& cw = cams.local();
                const double z = grid.z[iz], scl = scale[iz];
                engine->begin_plane(z, scl, kfactor, ew);
                if (o.camera == RsdCamera::Gated && !confocal) {
                    for (std::size_t i = 0; i < nxo; ++i)
                        for (std::size_t j = 0; j < nyo; ++j) {
                            double x = o.perspective ? grid.x[nxo / 2] + (grid.x[i] - grid.x[nxo / 2]) * scl : grid.x[i];
                            double y = o.perspective ? grid.y[nyo / 2] + (grid.y[j] - grid.y[nyo / 2]) * scl : grid.y[j];
                            double t = length(Vec3(x, y, z) - xl);
                            std::size_t q = i * nyo + j;
                            cw.tv[q] = t;
                            if (band.uniform) {
                                cw.gate[q] = std::polar(1.0, band.omega[0] * t);
                                cw.gstep[q] = std::polar(1.0, band.d_omega * t);
                            }
                        }
                }
                if (sum_first) ew.acc.zero();
                std::fill(cw.A.begin(), cw.A.end(), cfloat(0));
                std::fill(cw.I.begin(), cw.I.end(), 0.0f);
                const std::size_t P = engine->plane(), B = engine->batch();
                for (std::size_t f0 = 0; f0 < nf; f0 += B) {
                    std::size_t nb = std::min(B, nf - f0);
                    if (sum_first) {
                        engine->products(f0, nb, ew, ew.acc.data());
                        continue;
                    }
                    engine->products(f0, nb, ew);
                    engine->inverse_batch(ew);
                    for (std::size_t b = 0; b < nb; ++b) {
                        std::size_t f = f0 + b;
                        engine->crop(ew.batch.data() + b * P, cw.field.data());
                        if (o.camera == RsdCamera::Gated) {
                            for (std::size_t q = 0; q < nout; ++q) {
                                std::complex<double> g;
                                if (band.uniform) {
                                    g = cw.gate[q];
                                    cw.gate[q] *= cw.gstep[q];
                                } else {
                                    g = std::polar(1.0, band.omega[f] * cw.tv[q]);
                                }
                                cw.A[q] += cw.field[q] * static_cast<cfloat>(g);
                            }
                        } else if (o.camera == RsdCamera::Photo) {
                            for (std::size_t q = 0; q < nout; ++q) cw.I[q] += std::norm(cw.field[q]);
                        } else {
                            std::copy(cw.field.begin(), cw.field.end(), cw.T.begin() + f * nout);
                        }
                    }
                }
                if (sum_first) {
                    engine->inverse_one(ew);
                    engine->crop(ew.acc.data(), cw.A.data());
                }
                const std::size_t nvox = nout * nz;
                if (o.camera == RsdCamera::Gated) {
                    for (std::size_t q = 0; q < nout; ++q) {
                        if (accumulate) cvol[(iz - cz0) * nout + q] += cw.A[q];
                        else v.data[q * nz + iz] = std::abs(cw.A[q]);
                    }
                } else if (o.camera == RsdCamera::Photo) {
                    // sum_f |u_f|^2 dOmega / 2pi (Parseval) with u_f already carrying one dOmega / 2pi
                    const float inv_q = static_cast<float>(1.0 / W.quadrature);
                    for (std::size_t q = 0; q < nout; ++q) v.data[q * nz + iz] += cw.I[q] * inv_q;
                } else {
                    // Per voxel: P(t_j) = sum_f u_f e^{i Omega_f (t_j - t_ref)}, t_j = tau0 + j dt, by one
                    // inverse FFT of the band placed at its bins (Omega_f = 2 pi m_f / (N dt)).
                    double tref = confocal ? 2 * z : 0.0;
                    for (std::size_t i = 0; i < nxo; ++i) {
                        cw.tb.zero();
                        for (std::size_t f = 0; f < nf; ++f) {
                            cfloat ph = static_cast<cfloat>(std::polar(1.0, band.omega[f] * (tau0 - tref)));
                            const cfloat* u = &cw.T[f * nout + i * nyo];
                            for (std::size_t j = 0; j < nyo; ++j) cw.tb[j * n_tr + band.rows[f]] = u[j] * ph;
                        }
                        tr_plan.execute(cw.tb.data(), cw.tb.data());
                        for (std::size_t fr = 0; fr < frames; ++fr)
                            for (std::size_t j = 0; j < nyo; ++j)
                                v.data[fr * nvox + (i * nyo + j) * nz + iz] = std::abs(cw.tb[j * n_tr + frame_bins[fr]]);
                    }
                }
                progress.advance();
            });
            }
        }
        if (accumulate && nsec > 1) {
            fill_from_accumulator(cvol, za, zb, za);
            std::fill(cvol.begin(), cvol.end(), cfloat(0));
        }
    }
    progress.finish();
    const std::string solver = engine->name();
    const std::size_t padded_x = engine->mx(), padded_y = engine->my();
    if (accumulate && nsec == 1) {
        works.clear();
        cams.clear();
        engine.reset();
        v.allocate();
        fill_from_accumulator(cvol, 0, nz, 0);
    }

    // Record everything used.
    const char* cam = o.camera == RsdCamera::Gated ? "time-gated (focused)"
                      : o.camera == RsdCamera::Photo ? "photography" : "transient";
    v.info["camera"] = cam;
    v.info["kernel"] = o.kernel == KernelKind::Rsd ? "rsd" : "fresnel";
    v.info["solver"] = solver;
    v.info["scan"] = scan;
    v.info["value"] = o.camera == RsdCamera::Photo ? "sum over frequencies of |P_F|^2" : "|P| (magnitude, not squared)";
    if (confocal) v.info["confocal_model"] = "RSD with doubled distances (Eq. 2.20), gate t = 0";
    else if (c.is_exhaustive()) v.info["exhaustive_model"] = "coherent sum over laser points of each sub-capture's gated field";
    else v.info["gate"] = "t = |x_v - x_ls| (Eq. 2.16)";
    v.info["wavelength"] = pulse.wavelength;
    v.info["wavelength_auto"] = std::isnan(p.wavelength);
    v.info["wavelength_undersampled"] = pulse.undersampled;
    if (pulse.limited_by_bin_width) v.info["wavelength_limited_by"] = "bin width (4x the wall spacing is too short for it)";
    v.info["cycles"] = pulse.cycles;
    v.info["sigma"] = pulse.sigma;
    v.info["spectrum_threshold"] = p.spectrum_threshold;
    v.info["frequencies"] = nf_used_max;
    v.info["frequency_block"] = fblock;
    v.info["frequency_blocks"] = nblocks;
    v.info["padded_grid"] = {padded_x, padded_y};
    v.info["sections"] = sec_info;
    v.info["depth_step_auto"] = auto_dz;
    v.info["voxel"] = {vox, nyo > 1 ? grid.y[1] - grid.y[0] : L.dy, nz > 1 ? grid.z[1] - grid.z[0] : 0.0};
    v.info["time_convention"] = "H_F = sum H exp(-i Omega t); kernel exp(+i k r)/r";
    if (o.perspective) {
        v.info["perspective_alpha"] = p.perspective_alpha;
        v.info["perspective"] = {{"axes", "x, y are the nearest plane's; plane iz has x_iz[i] = x[nx/2] + "
                                          "(x[i] - x[nx/2]) * scale[iz], likewise y"},
                                 {"scale", scale}};
    }
    if (o.camera == RsdCamera::Transient) {
        v.info["frames"] = frames;
        v.info["t_axis"] = confocal ? "round-trip path of a planar virtual pulse (frame t shows depth t/2 in focus)"
                                    : "path from the virtual source at the laser point";
    }
    v.info["threads"] = threads;
    v.info["peak_memory_estimate_bytes"] = bytes;
    v.info["run_time_s"] = timer.seconds();
    return v;
}

}  // namespace

Volume run_rsd(const Capture& c, const Params& p, const RsdOptions& o) {
    if (p.threads < 0) throw InputError("--threads", "must be >= 0");
    if (p.threads == 0) return run_rsd_impl(c, p, o);
    tbb::task_arena arena(p.threads);
    return arena.execute([&] { return run_rsd_impl(c, p, o); });
}

}  // namespace nlos::recon
