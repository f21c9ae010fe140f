#include "analysis/wdf.h"

#include <algorithm>
#include <cmath>
#include <functional>

#include <tbb/parallel_for.h>

#include "core/error.h"
#include "core/fft.h"
#include "core/units.h"

namespace nlos::analysis {

using cd = std::complex<double>;

Grid1 centred_grid(std::size_t n, double dx) {
    if (n < 8) throw InputError("--n", "need at least 8 samples");
    if (!(dx > 0)) throw InputError("--dx", "sample spacing must be positive");
    return {-0.5 * dx * double(n - 1), dx, n};
}

double Wdf::max_abs() const {
    double m = 0;
    for (double v : w) m = std::max(m, std::abs(v));
    return m;
}

Wdf wigner(const Field1& f, const Grid1& g) {
    if (f.size() != g.n) throw InputError("field", "field and grid differ in size");
    std::size_t n = g.n;
    Wdf out;
    out.grid = g;
    out.nmu = n;
    out.dmu = 1 / (2 * double(n) * g.dx);
    out.w.assign(n * n, 0.0);
    FftBuffer proto(n);
    // One plan, executed on per-row aligned buffers (fftwf_execute_dft is thread-safe).
    FftPlan plan({int(n)}, 1, proto.data(), proto.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
    tbb::parallel_for(std::size_t(0), n, [&](std::size_t i) {
        FftBuffer buf(n);
        buf.zero();
        long kmax = static_cast<long>(std::min(i, n - 1 - i));
        for (long k = -kmax; k <= kmax; ++k) {
            cd r = f[i + k] * std::conj(f[i - k]);
            buf[static_cast<std::size_t>((k + long(n)) % long(n))] = cfloat(float(r.real()), float(r.imag()));
        }
        plan.execute(buf.data(), buf.data());
        for (std::size_t m = 0; m < n; ++m) {
            std::size_t src = (m + n / 2) % n;                      // shift: bin m holds mu index m - n/2
            out.w[i * n + m] = double(buf[src].real()) * 2 * g.dx;  // lag step tau = 2 dx
        }
    });
    return out;
}

namespace {

Field1 convolve(const Field1& f, const Grid1& g, const std::function<cd(double)>& h) {
    Field1 out(g.n);
    tbb::parallel_for(std::size_t(0), g.n, [&](std::size_t o) {
        cd acc = 0;
        for (std::size_t i = 0; i < g.n; ++i) acc += f[i] * h(g.x(o) - g.x(i));
        out[o] = acc * g.dx;
    });
    return out;
}

void check_prop(const Grid1& g, double z, double lambda) {
    if (!(z > 0)) throw InputError("--z", "propagation distance must be positive");
    if (!(lambda > 0)) throw InputError("--wavelength", "wavelength must be positive");
    if (g.dx > 0.25 * lambda) throw InputError("--dx", "sample the field at a quarter wavelength or finer for its WDF");
}

}  // namespace

Field1 propagate_rsd(const Field1& f, const Grid1& g, double z, double lambda, bool conj) {
    check_prop(g, z, lambda);
    double k = 2 * kPi / lambda * (conj ? -1 : 1);
    return convolve(f, g, [&](double x) {
        double r = std::sqrt(x * x + z * z);
        return std::polar(1 / r, k * r);
    });
}

Field1 propagate_fresnel(const Field1& f, const Grid1& g, double z, double lambda, bool conj) {
    check_prop(g, z, lambda);
    double k = 2 * kPi / lambda * (conj ? -1 : 1);
    return convolve(f, g, [&](double x) { return std::polar(1 / z, k * (z + x * x / (2 * z))); });
}

Wdf fresnel_shear(const Wdf& wi, double z, double lambda, bool conj) {
    Wdf o = wi;
    std::fill(o.w.begin(), o.w.end(), 0.0);
    double s = (conj ? -1 : 1) * z * lambda;
    std::size_t n = wi.grid.n;
    for (std::size_t i = 0; i < n; ++i)
        for (std::size_t m = 0; m < wi.nmu; ++m) {
            double xs = wi.grid.x(i) - s * wi.mu(m);
            double u = (xs - wi.grid.x0) / wi.grid.dx;
            if (u < 0 || u > double(n - 1)) continue;
            std::size_t a = std::min(static_cast<std::size_t>(u), n - 2);
            double t = u - double(a);
            o.w[i * wi.nmu + m] = (1 - t) * wi.w[a * wi.nmu + m] + t * wi.w[(a + 1) * wi.nmu + m];
        }
    return o;
}

Wdf rsd_wdf_convolution(const Wdf& wi, double z, double lambda, bool conj) {
    const Grid1& g = wi.grid;
    check_prop(g, z, lambda);
    // The kernel on a grid twice as long, so every difference x - x' of the field's grid is covered.
    Grid1 gk = centred_grid(2 * g.n, g.dx);
    gk.x0 = -g.dx * double(g.n);
    double k = 2 * kPi / lambda * (conj ? -1 : 1);
    Field1 h(gk.n);
    for (std::size_t i = 0; i < gk.n; ++i) {
        double r = std::sqrt(gk.x(i) * gk.x(i) + z * z);
        h[i] = std::polar(1 / r, k * r);
    }
    Wdf wh = wigner(h, gk);  // dmu = 1/(4 n dx): every second bin matches the field's dmu
    Wdf o = wi;
    std::fill(o.w.begin(), o.w.end(), 0.0);
    tbb::parallel_for(std::size_t(0), g.n, [&](std::size_t i) {
        for (std::size_t m = 0; m < wi.nmu; ++m) {
            std::size_t mk = 2 * m;  // same mu in the kernel's finer frequency grid
            double acc = 0;
            for (std::size_t j = 0; j < g.n; ++j) {
                long d = long(i) - long(j) + long(g.n);  // index of x_i - x_j on the kernel grid
                acc += wh.w[std::size_t(d) * wh.nmu + mk] * wi.w[j * wi.nmu + m];
            }
            o.w[i * wi.nmu + m] = acc * g.dx;
        }
    });
    return o;
}

double wdf_difference(const Wdf& a, const Wdf& b) {
    if (a.w.size() != b.w.size()) throw InputError("wdf", "WDFs differ in size");
    double ma = a.max_abs(), mb = b.max_abs(), num = 0, den = 0;
    if (ma == 0 || mb == 0) return ma == mb ? 0 : 1;
    for (std::size_t i = 0; i < a.w.size(); ++i) {
        double x = a.w[i] / ma, y = b.w[i] / mb;
        num += (x - y) * (x - y);
        den += x * x;
    }
    return std::sqrt(num / den);
}

Wdf wdf_abs_difference(const Wdf& a, const Wdf& b) {
    if (a.w.size() != b.w.size()) throw InputError("wdf", "WDFs differ in size");
    Wdf d = a;
    double ma = a.max_abs(), mb = b.max_abs();
    for (std::size_t i = 0; i < a.w.size(); ++i) d.w[i] = std::abs((ma ? a.w[i] / ma : 0) - (mb ? b.w[i] / mb : 0));
    return d;
}

IlluminationWdfs illumination_wdfs(const Field1& object, const Grid1& g, double z, double lambda, bool confocal,
                                   double half_aperture, double x_i) {
    check_prop(g, z, lambda);
    if (object.size() != g.n) throw InputError("object", "object and grid differ in size");
    Field1 u;
    if (confocal) {
        if (!(half_aperture > 0)) throw InputError("--aperture", "aperture half-width must be positive");
        Field1 T(g.n);
        for (std::size_t i = 0; i < g.n; ++i) T[i] = std::abs(g.x(i)) <= half_aperture ? 1.0 : 0.0;
        u = propagate_rsd(T, g, z, lambda);
    } else {
        u.resize(g.n);
        double k = 2 * kPi / lambda;
        for (std::size_t i = 0; i < g.n; ++i) {
            double r = std::sqrt((g.x(i) - x_i) * (g.x(i) - x_i) + z * z);
            u[i] = std::polar(1 / r, k * r);
        }
    }
    Field1 p(g.n);
    for (std::size_t i = 0; i < g.n; ++i) p[i] = u[i] * object[i];
    IlluminationWdfs out;
    out.rsd = wigner(propagate_rsd(p, g, z, lambda, true), g);
    out.fresnel = wigner(propagate_fresnel(p, g, z, lambda, true), g);
    out.difference = wdf_difference(out.rsd, out.fresnel);
    return out;
}

}  // namespace nlos::analysis
