// Complex array kernels for the RSD hot loops, written on the real and imaginary parts so the
// compiler can vectorise them (std::complex's operator* checks for NaN results and calls
// __mulsc3, which prevents that).
#pragma once
#include <complex>
#include <cstddef>

namespace nlos::recon {

// a[i] *= b[i]
template <class T>
inline void cmul_inplace(std::complex<T>* a, const std::complex<T>* b, std::size_t n) {
    T* x = reinterpret_cast<T*>(a);
    const T* y = reinterpret_cast<const T*>(b);
    for (std::size_t i = 0; i < n; ++i) {
        T ar = x[2 * i], ai = x[2 * i + 1], br = y[2 * i], bi = y[2 * i + 1];
        x[2 * i] = ar * br - ai * bi;
        x[2 * i + 1] = ar * bi + ai * br;
    }
}

// acc[i] += a[i] * b[i]
template <class T>
inline void cmul_acc(std::complex<T>* acc, const std::complex<T>* a, const std::complex<T>* b, std::size_t n) {
    T* s = reinterpret_cast<T*>(acc);
    const T* x = reinterpret_cast<const T*>(a);
    const T* y = reinterpret_cast<const T*>(b);
    for (std::size_t i = 0; i < n; ++i) {
        T ar = x[2 * i], ai = x[2 * i + 1], br = y[2 * i], bi = y[2 * i + 1];
        s[2 * i] += ar * br - ai * bi;
        s[2 * i + 1] += ar * bi + ai * br;
    }
}

// acc[i] += a[i]
template <class T>
inline void cadd(std::complex<T>* acc, const std::complex<T>* a, std::size_t n) {
    T* s = reinterpret_cast<T*>(acc);
    const T* x = reinterpret_cast<const T*>(a);
    for (std::size_t i = 0; i < 2 * n; ++i) s[i] += x[i];
}

}  // namespace nlos::recon
