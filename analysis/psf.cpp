#include "analysis/psf.h"

#include <algorithm>
#include <cmath>
#include <string>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/fft.h"
#include "core/units.h"

namespace nlos::analysis {

namespace {

using cd = std::complex<double>;

double wave_number(double lambda, Illumination il) { return (il == Illumination::Confocal ? 4 : 2) * kPi / lambda; }

void check_aperture(const Aperture& a, double lambda, Illumination il, const double t[3]) {
    if (!(a.half_x > 0) || !(a.half_y >= 0) || !(a.spacing > 0))
        throw InputError("--aperture", "aperture and spacing must be positive");
    if (!(lambda > 0)) throw InputError("--wavelength", "wavelength must be positive");
    double eff = il == Illumination::Confocal ? 0.5 * lambda : lambda;
    if (eff < 2 * a.spacing)
        throw InputError("--wavelength", "wall spacing " + std::to_string(a.spacing) +
                                             " m aliases an effective wavelength of " + std::to_string(eff) +
                                             " m (need >= 2x the spacing)");
    if (!(t[2] > 0)) throw InputError("--target", "target must be in the hidden scene (z > 0)");
    double pts = (2 * a.half_x / a.spacing + 1) * (2 * a.half_y / a.spacing + 1);
    if (pts > 4e6) throw InputError("--spacing", "more than 4 million wall samples");
}

std::vector<std::array<double, 2>> wall_samples(const Aperture& a) {
    std::vector<std::array<double, 2>> w;
    long nx = std::lround(std::floor(a.half_x / a.spacing)), ny = std::lround(std::floor(a.half_y / a.spacing));
    for (long i = -nx; i <= nx; ++i)
        for (long j = -ny; j <= ny; ++j) w.push_back({i * a.spacing, j * a.spacing});
    return w;
}

// Width of a normalised, single-peaked profile at level `level` (interpolated) and the mean
// distance to the first local minimum on each side.
void widths(const std::vector<double>& x, const std::vector<double>& v, double level, double& width, double& zero) {
    std::size_t pk = std::max_element(v.begin(), v.end()) - v.begin();
    double l = x.front(), r = x.back();
    for (std::size_t i = pk; i > 0; --i)
        if (v[i - 1] < level) {
            l = x[i - 1] + (level - v[i - 1]) / (v[i] - v[i - 1]) * (x[i] - x[i - 1]);
            break;
        }
    for (std::size_t i = pk; i + 1 < v.size(); ++i)
        if (v[i + 1] < level) {
            r = x[i] + (v[i] - level) / (v[i] - v[i + 1]) * (x[i + 1] - x[i]);
            break;
        }
    width = r - l;
    std::size_t il = pk, ir = pk;
    while (il > 0 && v[il - 1] <= v[il]) --il;
    while (ir + 1 < v.size() && v[ir + 1] <= v[ir]) ++ir;
    zero = 0.5 * ((x[pk] - x[il]) + (x[ir] - x[pk]));
}

}  // namespace

std::vector<std::complex<double>> rsd_focus(const Aperture& a, double lambda, Illumination il, const double t[3],
                                            const std::vector<std::array<double, 3>>& at) {
    check_aperture(a, lambda, il, t);
    double k = wave_number(lambda, il);
    auto w = wall_samples(a);
    std::vector<double> rt(w.size());
    for (std::size_t i = 0; i < w.size(); ++i)
        rt[i] = std::sqrt((w[i][0] - t[0]) * (w[i][0] - t[0]) + (w[i][1] - t[1]) * (w[i][1] - t[1]) + t[2] * t[2]);
    std::vector<cd> out(at.size());
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, at.size()), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t q = r.begin(); q < r.end(); ++q) {
            cd acc = 0;
            for (std::size_t i = 0; i < w.size(); ++i) {
                double dx = w[i][0] - at[q][0], dy = w[i][1] - at[q][1];
                double rx = std::sqrt(dx * dx + dy * dy + at[q][2] * at[q][2]);
                double ph = k * (rt[i] - rx);
                acc += cd(std::cos(ph), std::sin(ph)) / (rt[i] * rx);
            }
            out[q] = acc;
        }
    });
    return out;
}

PsfProfile rsd_psf_profile(const Aperture& a, double lambda, Illumination il, const double t[3], double half_range,
                           std::size_t n) {
    if (n < 5 || !(half_range > 0))
        throw InputError("--points", "need at least 5 profile points over a positive range");
    std::vector<std::array<double, 3>> at;
    PsfProfile p;
    for (std::size_t i = 0; i < n; ++i) {
        double o = -half_range + 2 * half_range * i / (n - 1);
        p.offset.push_back(o);
        at.push_back({t[0] + o, t[1], t[2]});
    }
    auto u = rsd_focus(a, lambda, il, t, at);
    double mx = 0;
    for (auto& c : u) mx = std::max(mx, std::norm(c));
    for (auto& c : u) p.intensity.push_back(std::norm(c) / mx);
    widths(p.offset, p.intensity, 0.5, p.fwhm, p.first_zero);
    return p;
}

PsfImage rsd_psf_image(const Aperture& a, double lambda, Illumination il, const double t[3], std::size_t n, double step,
                       double threshold) {
    if (n < 4 || n % 2 || !(step > 0)) throw InputError("--n", "image size must be even and >= 4 with a positive step");
    std::vector<std::array<double, 3>> at;
    for (std::size_t ix = 0; ix < n; ++ix)
        for (std::size_t iy = 0; iy < n; ++iy)
            at.push_back({t[0] + (double(ix) - 0.5 * n) * step, t[1] + (double(iy) - 0.5 * n) * step, t[2]});
    auto u = rsd_focus(a, lambda, il, t, at);
    PsfImage img;
    img.n = n;
    img.step = step;
    FftBuffer buf(n * n);
    for (std::size_t i = 0; i < n * n; ++i) {
        img.intensity.push_back(float(std::norm(u[i])));
        buf[i] = cfloat(float(u[i].real()), float(u[i].imag()));
    }
    FftPlan plan({int(n), int(n)}, 1, buf.data(), buf.data(), FFTW_FORWARD);
    plan.execute();
    img.spectrum.assign(n * n, 0.0f);
    auto sh = [n](std::size_t i) { return fft_centred_position(i, n); };
    for (std::size_t ix = 0; ix < n; ++ix)
        for (std::size_t iy = 0; iy < n; ++iy) img.spectrum[sh(ix) * n + sh(iy)] = std::abs(buf[ix * n + iy]);
    double df = 1 / (n * step), mx = 0;
    for (std::size_t ix = 0; ix < n; ++ix) mx = std::max(mx, double(img.spectrum[ix * n + n / 2]));
    img.f_lo = 0;
    img.f_hi = 0;
    for (std::size_t ix = 0; ix < n; ++ix)
        if (img.spectrum[ix * n + n / 2] >= threshold * mx) {
            double f = (double(ix) - 0.5 * n) * df;
            img.f_lo = std::min(img.f_lo, f);
            img.f_hi = std::max(img.f_hi, f);
        }
    return img;
}

double phasor_resolution(double lambda, double w, double z, Illumination il) {
    double s = w / std::sqrt(w * w + z * z);
    return (il == Illumination::Confocal ? 0.25 : 0.5) * lambda / s;
}

double confocal_lateral_resolution(double gamma, double w, double z) {
    return gamma * std::sqrt(w * w + z * z) / (2 * w);
}
double confocal_axial_resolution(double gamma) { return gamma / 2; }

void rsd_spectrum_bounds(double lambda, double w, double xt, double z, Illumination il, double& f_lo, double& f_hi) {
    double m = il == Illumination::Confocal ? 2 : 1;
    f_hi = m * (w - xt) / std::sqrt((w - xt) * (w - xt) + z * z) / lambda;
    f_lo = m * (-w - xt) / std::sqrt((w + xt) * (w + xt) + z * z) / lambda;
}

ConfocalPsf confocal_bp_psf(const Aperture& a, double gamma, const double t[3], double half_range, std::size_t n) {
    if (!(gamma > 0)) throw InputError("--gamma", "pulse FWHM must be positive");
    if (!(t[2] > 0)) throw InputError("--target", "target must be in the hidden scene (z > 0)");
    if (n < 5 || !(half_range > 0))
        throw InputError("--points", "need at least 5 profile points over a positive range");
    if (!(a.spacing > 0) || !(a.half_x > 0)) throw InputError("--aperture", "aperture and spacing must be positive");
    auto w = wall_samples(a);
    double sigma = gamma / (2 * std::sqrt(2 * std::log(2.0)));
    auto bp = [&](double x, double y, double z) {
        double s = 0;
        for (auto& q : w) {
            double rt = std::sqrt((q[0] - t[0]) * (q[0] - t[0]) + (q[1] - t[1]) * (q[1] - t[1]) + t[2] * t[2]);
            double rx = std::sqrt((q[0] - x) * (q[0] - x) + (q[1] - y) * (q[1] - y) + z * z);
            double d = 2 * (rx - rt);
            s += std::exp(-0.5 * d * d / (sigma * sigma));
        }
        return s;
    };
    ConfocalPsf p;
    for (std::size_t i = 0; i < n; ++i) {
        double o = -half_range + 2 * half_range * i / (n - 1);
        p.lateral_offset.push_back(o);
        p.axial_offset.push_back(o);
    }
    p.lateral.resize(n);
    p.axial.resize(n);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        p.lateral[i] = bp(t[0] + p.lateral_offset[i], t[1], t[2]);
        p.axial[i] = bp(t[0], t[1], t[2] + p.axial_offset[i]);
    });
    for (auto* v : {&p.lateral, &p.axial}) {
        double mx = *std::max_element(v->begin(), v->end());
        for (double& x : *v) x /= mx;
    }
    double wl, zl, wa, za;
    widths(p.lateral_offset, p.lateral, 0.5, wl, zl);
    widths(p.axial_offset, p.axial, 0.5, wa, za);
    p.lateral_hwhm = 0.5 * wl;
    p.axial_hwhm = 0.5 * wa;
    return p;
}

FresnelErrorMap fresnel_error_map(double half_aperture, double spacing, double lambda, Illumination il,
                                  const std::vector<double>& depth, const std::vector<double>& offset, double window,
                                  std::size_t n_window) {
    Aperture a{half_aperture, 0, spacing};
    double t0[3] = {0, 0, depth.empty() ? 0.0 : depth.front()};
    check_aperture(a, lambda, il, t0);
    if (depth.empty() || offset.empty()) throw InputError("--depths", "need depths and offsets");
    if (n_window < 3 || !(window > 0)) throw InputError("--window", "need a positive window of at least 3 points");
    for (double z : depth)
        if (!(z > 0)) throw InputError("--depths", "depths must be positive");
    double k = wave_number(lambda, il);
    auto w = wall_samples(a);
    FresnelErrorMap m{depth, offset, std::vector<float>(depth.size() * offset.size(), 0.0f)};
    tbb::parallel_for(std::size_t(0), depth.size() * offset.size(), [&](std::size_t q) {
        double z = depth[q / offset.size()], xt = offset[q % offset.size()];
        double num = 0, den = 0;
        for (std::size_t j = 0; j < n_window; ++j) {
            double x = xt - window + 2 * window * j / (n_window - 1);
            cd ur = 0, uf = 0;
            for (auto& p : w) {
                double rt = std::sqrt((p[0] - xt) * (p[0] - xt) + z * z);
                double rx = std::sqrt((p[0] - x) * (p[0] - x) + z * z);
                cd src = std::polar(1 / rt, k * rt);
                ur += src * std::polar(1 / rx, -k * rx);
                double fr = z + (p[0] - x) * (p[0] - x) / (2 * z);
                uf += src * std::polar(1 / z, -k * fr);
            }
            num += std::norm(ur - uf);
            den += std::norm(ur);
        }
        m.error[q] = float(std::sqrt(num / den));
    });
    return m;
}

}  // namespace nlos::analysis
