// The band limit's decisions (rsd_spectral.h): which terms of the transfer function are active at
// which depths. One translation unit, compiled with -ffp-contract=off (recon/CMakeLists.txt), and
// one inline rule (Decide) for the vector loop and the scalar functions, so both round every
// expression the same way and agree bit for bit.
#include <algorithm>
#include <cmath>
#include <limits>

#include "core/units.h"
#include "recon/fast_math.h"
#include "recon/rsd/rsd_spectral.h"

namespace nlos::recon {

namespace {

// Depth bounds along one axis, from the stationary offset z * kx / slope and inv = 1 / kx (+-inf at
// kx = 0, where lo * inf = -inf and hi * inf = +inf keep every depth when lo < 0 < hi and none
// otherwise; window ends are half-sample offsets, never 0).
inline double axis_lo(double kx, double inv, double lo, double hi) { return (kx < 0 ? hi : lo) * inv; }
inline double axis_hi(double kx, double inv, double lo, double hi) { return (kx < 0 ? lo : hi) * inv; }

// One term's dispersion and depth interval in metres. Written with plain selects (no std::max, no
// runtime bool): GCC 12 vectorises it only so.
template <bool fresnel>
struct Decide {
    double kz, slope, zl, zh;
    bool ok;
    Decide(double k, double kx2, double zx_lo, double zx_hi, double y, const OffsetWindow& w) {
        const double iy = 1.0 / y, k2 = kx2 + y * y, kz2 = k * k - k2;
        ok = fresnel || kz2 > 0;
        const double root = std::sqrt(kz2 > 0 ? kz2 : 1.0);
        kz = fresnel ? k - k2 / (k + k) : root;
        slope = fresnel ? k : root;
        double a = zx_lo * slope;
        const double ay = axis_lo(y, iy, w.lo_y, w.hi_y) * slope;
        a = a > ay ? a : ay;
        zl = a > 0.0 ? a : 0.0;
        double b = zx_hi * slope;
        const double by = axis_hi(y, iy, w.lo_y, w.hi_y) * slope;
        zh = b < by ? b : by;
    }
};

// Planes [a, b] of z0 + j dz inside [zl, zh], clamped to [0, 1e9] and [-1, top] (active iff b >= a).
inline void planes(double zl, double zh, double z0, double idz, double top, double& a, double& b) {
    a = std::ceil((zl - z0) * idz);
    a = a > 0.0 ? a : 0.0;
    a = a < 1e9 ? a : 1e9;
    b = std::floor((zh - z0) * idz);
    b = b < top ? b : top;
    b = b > -1.0 ? b : -1.0;
}

template <bool fresnel>
TfTerm term(double kx, double ky, double k, const OffsetWindow& w) {
    const double ix = 1.0 / kx;
    Decide<fresnel> d(k, kx * kx, axis_lo(kx, ix, w.lo_x, w.hi_x), axis_hi(kx, ix, w.lo_x, w.hi_x), ky, w);
    TfTerm t;
    if (!d.ok) return t;
    t.kz = d.kz;
    t.amp = 2 * kPi / d.slope;
    t.z_lo = d.zl;
    t.z_hi = d.zh;
    return t;
}

template <bool fresnel>
NLOS_CLONES void term_planes_impl(const double* __restrict k, double kx, const double* __restrict ky, std::size_t n,
                                  const OffsetWindow& win, double z0, double dz, std::size_t nz, double* __restrict kz,
                                  int* __restrict lo, int* __restrict len) {
    const OffsetWindow w = win;
    const double top = static_cast<double>(nz) - 1, idz = 1.0 / dz, ix = 1.0 / kx, kx2 = kx * kx;
    const double zx_lo = axis_lo(kx, ix, w.lo_x, w.hi_x), zx_hi = axis_hi(kx, ix, w.lo_x, w.hi_x);
    for (std::size_t i = 0; i < n; ++i) {
        Decide<fresnel> d(k[i], kx2, zx_lo, zx_hi, ky[i], w);
        double a, b;
        planes(d.zl, d.zh, z0, idz, top, a, b);
        const bool on = d.ok & (b >= a);
        const double lod = on ? a : static_cast<double>(kInactivePlane), lend = on ? b - a : 0.0;
        kz[i] = d.ok ? d.kz : 0.0;
        lo[i] = static_cast<int>(lod);
        len[i] = static_cast<int>(lend);
    }
}

}  // namespace

TfTerm tf_term(KernelKind kind, double kx, double ky, double k, const OffsetWindow& w) {
    return kind == KernelKind::Fresnel ? term<true>(kx, ky, k, w) : term<false>(kx, ky, k, w);
}

std::complex<double> tf_value(KernelKind kind, double kx, double ky, double k, double z, const OffsetWindow& w) {
    TfTerm t = tf_term(kind, kx, ky, k, w);
    if (!t.active() || z < t.z_lo || z > t.z_hi) return 0.0;
    return std::complex<double>(0.0, t.amp) * std::polar(1.0, z * t.kz);
}

PlaneRange active_planes(const TfTerm& t, double z0, double dz, std::size_t nz) {
    PlaneRange r;
    if (!t.active() || nz == 0) return r;
    double a, b;
    planes(t.z_lo, t.z_hi, z0, 1.0 / dz, static_cast<double>(nz) - 1, a, b);
    if (b < a) return r;
    r.lo = static_cast<long>(a);
    r.hi = static_cast<long>(b);
    return r;
}

void term_planes(KernelKind kind, const double* k, double kx, const double* ky, std::size_t n, const OffsetWindow& w,
                 double z0, double dz, std::size_t nz, double* kz, int* lo, int* len) {
    if (kind == KernelKind::Fresnel)
        term_planes_impl<true>(k, kx, ky, n, w, z0, dz, nz, kz, lo, len);
    else
        term_planes_impl<false>(k, kx, ky, n, w, z0, dz, nz, kz, lo, len);
}

}  // namespace nlos::recon
