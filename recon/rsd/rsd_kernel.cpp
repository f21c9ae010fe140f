#include "recon/rsd/rsd_kernel.h"

#include <cmath>

#include "core/error.h"
#include "core/units.h"

namespace nlos::recon {

std::complex<double> kernel_value(KernelKind kind, double x, double y, double z, double k) {
    if (kind == KernelKind::Fresnel) {
        double len = z + (x * x + y * y) / (2 * z);
        return std::polar(1.0 / z, k * len);
    }
    double r = std::sqrt(x * x + y * y + z * z);
    return std::polar(1.0 / r, k * r);
}

namespace {
std::size_t wrap(long v, std::size_t m) {
    long r = v % static_cast<long>(m);
    return static_cast<std::size_t>(r < 0 ? r + static_cast<long>(m) : r);
}
}  // namespace

RsdPropagator::RsdPropagator(const PlaneGeometry& g, KernelKind kind, std::size_t batch)
    : g_(g), kind_(kind), batch_(batch ? batch : 1) {
    if (!g.nx_in || !g.ny_in || !g.nx_out || !g.ny_out) throw Error("RsdPropagator: empty plane");
    mx_ = next_fast_size(g.nx_in + g.nx_out - 1);
    my_ = next_fast_size(g.ny_in + g.ny_out - 1);
    cx_.resize(g.nx_out);
    cy_.resize(g.ny_out);
    for (std::size_t i = 0; i < g.nx_out; ++i) cx_[i] = wrap(static_cast<long>(i) + g.ox, mx_);
    for (std::size_t j = 0; j < g.ny_out; ++j) cy_[j] = wrap(static_cast<long>(j) + g.oy, my_);
    std::vector<int> dims = {static_cast<int>(mx_), static_cast<int>(my_)};
    FftBuffer b(batch_ * plane()), b1(plane());
    fwd_ = FftPlan(dims, static_cast<int>(batch_), b.data(), b.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
    inv_ = FftPlan(dims, static_cast<int>(batch_), b.data(), b.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree, 1);
    fwd1_ = FftPlan(dims, 1, b1.data(), b1.data(), FFTW_FORWARD, kFftPolicy | kFftArraysFree, 1);
    inv1_ = FftPlan(dims, 1, b1.data(), b1.data(), FFTW_BACKWARD, kFftPolicy | kFftArraysFree, 1);
}

void RsdPropagator::input_spectra(const cfloat* in, std::size_t count, std::size_t stride, cfloat* out) const {
    FftBuffer b(batch_ * plane());
    for (std::size_t f0 = 0; f0 < count; f0 += batch_) {
        b.zero();
        std::size_t nb = std::min(batch_, count - f0);
        for (std::size_t q = 0; q < nb; ++q) {
            const cfloat* src = in + (f0 + q) * stride;
            cfloat* dst = b.data() + q * plane();
            for (std::size_t i = 0; i < g_.nx_in; ++i)
                for (std::size_t j = 0; j < g_.ny_in; ++j) dst[i * my_ + j] = src[i * g_.ny_in + j];
        }
        forward_batch(b);
        std::copy(b.data(), b.data() + nb * plane(), out + f0 * plane());
    }
}

void RsdPropagator::crop(const cfloat* padded, cfloat* out, std::complex<float> scale) const {
    for (std::size_t i = 0; i < g_.nx_out; ++i)
        for (std::size_t j = 0; j < g_.ny_out; ++j) out[i * g_.ny_out + j] = scale * padded[cx_[i] * my_ + cy_[j]];
}

void RsdPropagator::sample_kernel(double k, double z, cfloat* out) const {
    for (std::size_t jx = 0; jx < mx_; ++jx)
        for (std::size_t jy = 0; jy < my_; ++jy) out[jx * my_ + jy] = 0;
    for (long dx = lo_x(); dx <= hi_x(); ++dx)
        for (long dy = lo_y(); dy <= hi_y(); ++dy)
            out[wrap(dx, mx_) * my_ + wrap(dy, my_)] =
                static_cast<cfloat>(kernel_value(kind_, dx * g_.dx, dy * g_.dy, z, k));
}

void RsdPropagator::propagate(const cfloat* u1, double k, double z, cfloat* u2) const {
    FftBuffer a(plane()), h(plane());
    a.zero();
    for (std::size_t i = 0; i < g_.nx_in; ++i)
        for (std::size_t j = 0; j < g_.ny_in; ++j) a[i * my_ + j] = u1[i * g_.ny_in + j];
    forward_one(a);
    sample_kernel(k, z, h.data());
    forward_one(h);
    for (std::size_t i = 0; i < plane(); ++i) a[i] *= h[i];
    inverse_one(a);
    crop(a.data(), u2, static_cast<float>(g_.dx * g_.dy / plane()));
}

std::vector<std::complex<double>> rsd_direct(const PlaneGeometry& g, KernelKind kind, const cfloat* u1, double k,
                                             double z) {
    std::vector<std::complex<double>> out(g.nx_out * g.ny_out);
    for (std::size_t i = 0; i < g.nx_out; ++i)
        for (std::size_t j = 0; j < g.ny_out; ++j) {
            std::complex<double> s = 0;
            for (std::size_t a = 0; a < g.nx_in; ++a)
                for (std::size_t b = 0; b < g.ny_in; ++b) {
                    double x = (static_cast<long>(i) + g.ox - static_cast<long>(a)) * g.dx;
                    double y = (static_cast<long>(j) + g.oy - static_cast<long>(b)) * g.dy;
                    s += std::complex<double>(u1[a * g.ny_in + b]) * kernel_value(kind, x, y, z, k);
                }
            out[i * g.ny_out + j] = s * (g.dx * g.dy);
        }
    return out;
}

std::vector<std::complex<double>> perspective_direct(const PerspectiveGeometry& g, KernelKind kind,
                                                     const std::vector<cfloat>& u1, double k, double z, double scale) {
    double d = g.voxel * scale;
    std::vector<std::complex<double>> out(g.nx_out * g.ny_out);
    for (std::size_t i = 0; i < g.nx_out; ++i)
        for (std::size_t j = 0; j < g.ny_out; ++j) {
            double xo = g.cx + (static_cast<double>(i) - static_cast<double>(g.nx_out / 2)) * d;
            double yo = g.cy + (static_cast<double>(j) - static_cast<double>(g.ny_out / 2)) * d;
            std::complex<double> s = 0;
            for (std::size_t a = 0; a < g.nx_in; ++a)
                for (std::size_t b = 0; b < g.ny_in; ++b) {
                    double xi = (static_cast<double>(a) - static_cast<double>(g.nx_in / 2)) * g.dx_in;
                    double yi = (static_cast<double>(b) - static_cast<double>(g.ny_in / 2)) * g.dy_in;
                    s += std::complex<double>(u1[a * g.ny_in + b]) * kernel_value(kind, xo - xi, yo - yi, z, k);
                }
            out[i * g.ny_out + j] = s * (g.dx_in * g.dy_in);
        }
    return out;
}

}  // namespace nlos::recon
