#include "recon/baselines/fk.h"

#include <tbb/enumerable_thread_specific.h>
#include <tbb/parallel_for.h>

#include <cmath>

#include "core/error.h"
#include "core/progress.h"

namespace nlos::recon {

double fk_memory_bytes(const PaddedShape& s) { return 8.0 * s.half_padded() + 2.0 * 4.0 * s.nx * s.ny * s.n; }

namespace {

// Stolt interpolation in place on the one-sided spectrum. Column (kx, ky) holds the temporal
// frequencies m = 0..pn/2; output index q (depth frequency q / (pn dz), dz = dt / 2) takes the
// value at m = sqrt(q^2 + (pn dt / 2)^2 (fx^2 + fy^2)) (dispersion f_t = |f| / 2: the field
// travels half a metre of depth per metre of path), times the Jacobian q / m. Only 0 < q < pn/2
// is kept, and m must lie below Nyquist, as fk.m's interpn(..., 'linear', 0) on its grid -M..M-1.
void stolt(const PaddedShape& s, FftBuffer& buf) {
    const std::size_t h = s.half();
    const long top = static_cast<long>(s.pn / 2) - 1;
    const double c = 0.5 * s.pn * s.dt;
    tbb::parallel_for(std::size_t(0), s.px, [&](std::size_t ix) {
        std::vector<cfloat> tmp(h);
        double fx = fft_signed_index(ix, s.px) / (s.px * s.dx);
        for (std::size_t iy = 0; iy < s.py; ++iy) {
            double fy = fft_signed_index(iy, s.py) / (s.py * s.dy);
            double lat = c * c * (fx * fx + fy * fy);
            cfloat* col = buf.data() + s.hindex(ix, iy, 0);
            std::copy(col, col + h, tmp.begin());
            col[0] = 0;
            for (long q = 1; q <= top; ++q) {
                double m = std::sqrt(double(q) * q + lat);
                long m0 = static_cast<long>(std::floor(m));
                double f = m - m0;
                cfloat v = 0;
                if (m0 < top || (m0 == top && f == 0.0)) {
                    v = tmp[m0] * static_cast<float>(1 - f);
                    if (f > 0) v += tmp[m0 + 1] * static_cast<float>(f);
                    v *= static_cast<float>(q / m);
                }
                col[q] = v;
            }
            for (std::size_t k = static_cast<std::size_t>(top) + 1; k < h; ++k) col[k] = 0;
        }
    });
}

// Inverse DFT over (kx, ky) of every kz plane of the one-sided array, in place (stride h).
// Planned (measured) on the empty buffer.
FftPlan plan_inverse_xy(const PaddedShape& s, FftBuffer& buf) {
    const int n[2] = {static_cast<int>(s.px), static_cast<int>(s.py)};
    const int h = static_cast<int>(s.half());
    fftwf_complex* p = reinterpret_cast<fftwf_complex*>(buf.data());
    fftwf_plan plan = fft_make_plan(
        0, true,
        [&](unsigned flags) {
            return fftwf_plan_many_dft(2, n, h, p, nullptr, h, 1, p, nullptr, h, 1, FFTW_BACKWARD, flags);
        },
        {}, 8.0 * s.half_padded());
    if (!plan) throw Error("FFTW could not make the strided (kx, ky) plan");
    return FftPlan(plan);
}

}  // namespace

NativeVolume fk_reconstruct(const ConfocalCube& cube, bool compensate_falloff, nlohmann::json& info) {
    PaddedShape s = padded_shape(cube.nx, cube.ny, cube.nt, cube.dx, cube.dy, cube.dt);
    // The steps go to the thread's progress observer, silently on stderr: each is a point where an
    // observer may stop the call (core/progress.h; the Python module's Ctrl-C).
    Progress steps("fk", 4, true);
    // Plans first, measured on the buffer while it holds nothing; then it is zeroed and filled.
    FftBuffer buf = big_buffer(s.half_padded(), false);
    FftPlan fwd = plan_real_3d(s, buf, true, true);
    FftPlan inv_xy = plan_inverse_xy(s, buf);
    FftBuffer probe(s.pn);
    FftPlan inv_z({static_cast<int>(s.pn)}, 1, probe.data(), probe.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree,
                  1);
    zero_buffer(buf);
    float* r = reinterpret_cast<float*>(buf.data());
    tbb::parallel_for(std::size_t(0), s.nx, [&](std::size_t ix) {
        for (std::size_t iy = 0; iy < s.ny; ++iy) {
            const float* col = cube.column(ix, iy);
            float* dst = r + s.rindex(ix, iy, 0);
            for (std::size_t k = 0; k < s.n; ++k) {
                // sample at t_k = k dt: the mean of the bins centred at (k -/+ 1/2) dt
                double v = 0.5 * (col[k] + (k > 0 ? col[k - 1] : 0.0f));
                double a = std::sqrt(std::max(v, 0.0));
                dst[k] = static_cast<float>(
                    compensate_falloff ? a * cube.falloff_t(k * s.dt) * cube.falloff_gain(k * s.dt) : a);
            }
        }
    });
    steps.advance();
    Timer t;
    fwd.execute();
    double fft_s = t.seconds();
    steps.advance();
    Timer ts;
    stolt(s, buf);
    double stolt_s = ts.seconds();
    steps.advance();
    t.reset();
    inv_xy.execute();
    steps.advance();
    NativeVolume nv = native_volume(cube, s, 0);
    const double scale = 1.0 / s.padded();
    const std::size_t h = s.half();
    tbb::enumerable_thread_specific<FftBuffer> temps([&] { return FftBuffer(s.pn); });
    tbb::parallel_for(std::size_t(0), s.nx, [&](std::size_t ix) {
        FftBuffer& tmp = temps.local();
        for (std::size_t iy = 0; iy < s.ny; ++iy) {
            const cfloat* src = buf.data() + s.hindex(ix, iy, 0);
            std::copy(src, src + h, tmp.data());
            std::fill(tmp.data() + h, tmp.data() + s.pn, cfloat(0));
            inv_z.execute(tmp.data(), tmp.data());
            float* out = nv.data.data() + (ix * s.ny + iy) * s.n;
            for (std::size_t k = 0; k < s.n; ++k) out[k] = static_cast<float>(std::norm(tmp[k]) * scale * scale);
        }
    });
    fft_s += t.seconds();
    info["padded_shape"] = {s.px, s.py, s.pn};
    info["fft_seconds"] = fft_s;
    info["stolt_seconds"] = stolt_s;
    info["fft_kind"] = "real-to-complex forward in place; inverse over (kx, ky) in place, then kz per column";
    info["compensate_falloff"] = compensate_falloff;
    info["prescale"] = compensate_falloff ? "sqrt(max(0, tau)) * t" : "sqrt(max(0, tau))";
    info["stolt"] = "linear interpolation along each (kx, ky) column, Jacobian kz / sqrt(kx^2 + ky^2 + kz^2)";
    return nv;
}

}  // namespace nlos::recon
