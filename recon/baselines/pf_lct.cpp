#include "recon/baselines/pf_lct.h"

#include <tbb/parallel_for.h>

#include <cmath>

#include "core/error.h"
#include "core/progress.h"
#include "core/units.h"
#include "recon/baselines/square_resampler.h"
#include "recon/wavelength.h"

namespace nlos::recon {

double pf_wavelength(double requested, double spacing, double dt, bool allow_aliasing) {
    const WavelengthRule rule{"phasor-field wavelength", "it would alias", 0, 2.0 * dt};
    return resolve_wavelength(requested, spacing, allow_aliasing, rule,
                              [&] { return std::max(4.0 * spacing, 4.0 * dt); });
}

NativeVolume pf_lct_reconstruct(const ConfocalCube& cube, const PfLctOptions& o, nlohmann::json& info) {
    if (!(o.cycles > 0)) throw InputError("--cycles", "must be positive");
    PaddedShape s = padded_shape(cube.nx, cube.ny, cube.nt, cube.dx, cube.dy, cube.dt);
    const double sigma = o.cycles * o.wavelength / 6.0;
    const long R = static_cast<long>(std::ceil(3.0 * sigma / s.dt));
    std::vector<cfloat> K(2 * R + 1);
    double env_sum = 0;
    for (long j = -R; j <= R; ++j) env_sum += std::exp(-0.5 * (j * s.dt) * (j * s.dt) / (sigma * sigma));
    for (long j = -R; j <= R; ++j) {
        double t = j * s.dt;
        double env = std::exp(-0.5 * t * t / (sigma * sigma)) / env_sum;
        K[j + R] = cfloat(static_cast<float>(env * std::cos(2 * kPi * t / o.wavelength)),
                          static_cast<float>(env * std::sin(2 * kPi * t / o.wavelength)));
    }
    Progress steps("pf-lct", 2, true);  // cancellation points, as in LCT's light cone (lct.cpp)
    SquareResampler rs(s.n);
    FftBuffer buf = big_buffer(s.padded());
    tbb::parallel_for(std::size_t(0), s.nx, [&](std::size_t ix) {
        std::vector<float> scaled(s.n);
        std::vector<cfloat> filt(s.n), u(s.n);
        for (std::size_t iy = 0; iy < s.ny; ++iy) {
            const float* col = cube.column(ix, iy);
            for (std::size_t k = 0; k < s.n; ++k) {
                double t = cube.falloff_t((k + 0.5) * s.dt);
                scaled[k] = o.compensate_falloff
                                ? static_cast<float>(col[k] * (t * t) * (t * t) * cube.falloff_gain((k + 0.5) * s.dt))
                                : col[k];
            }
            // filt[k] = sum_j scaled[k - j] K(j dt)
            for (long k = 0; k < static_cast<long>(s.n); ++k) {
                cfloat acc = 0;
                long j0 = std::max(-R, k - static_cast<long>(s.n) + 1), j1 = std::min(R, k);
                for (long j = j0; j <= j1; ++j) acc += scaled[k - j] * K[j + R];
                filt[k] = acc;
            }
            rs.forward(filt.data(), u.data());
            std::copy(u.begin(), u.end(), buf.data() + s.index(ix, iy, 0));
        }
    });
    steps.advance();
    lct_filter(s, buf, false, 0.0, info);
    steps.advance();
    NativeVolume nv = native_volume(cube, s, 0.25 * s.dt);
    tbb::parallel_for(std::size_t(0), s.nx, [&](std::size_t ix) {
        std::vector<float> v(s.n), z(s.n);
        for (std::size_t iy = 0; iy < s.ny; ++iy) {
            const cfloat* src = buf.data() + s.index(ix, iy, 0);
            for (std::size_t k = 0; k < s.n; ++k) v[k] = std::abs(src[k]);
            rs.inverse(v.data(), z.data());
            float* out = nv.data.data() + (ix * s.ny + iy) * s.n;
            std::copy(z.begin(), z.end(), out);
        }
    });
    info["wavelength"] = o.wavelength;
    info["cycles"] = o.cycles;
    info["pulse_sigma"] = sigma;
    info["kernel_taps"] = K.size();
    info["compensate_falloff"] = o.compensate_falloff;
    info["radiometric_scale"] = o.compensate_falloff ? "t^4 (diffuse 1/r^4)" : "none";
    info["backprojection"] =
        "LCT light-cone convolution conj(F); magnitude taken in the u = t^2 domain, then resampled to z";
    return nv;
}

}  // namespace nlos::recon
