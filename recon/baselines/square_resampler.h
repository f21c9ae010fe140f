// LCT's change of variables u = t^2 (O'Toole et al. 2018), as a sparse linear map on uniform bins.
#pragma once
#include <cstddef>
#include <vector>

namespace nlos::recon {

// LCT's change of variables u = t^2 on n uniform bins. Bin k of t covers [k, k+1) (units of dt),
// bin k of u covers [k n, (k+1) n) (units of dt^2). forward: each u bin receives the integral of
// the piecewise-constant t signal over the t interval whose square is that bin (so sums are
// conserved and a delta in t bin m lands in the u bins covering [m^2, (m+1)^2)). inverse: each t
// bin receives the integral of the piecewise-constant u signal over [m^2, (m+1)^2), also
// conserving sums (the density change v = (2z)^2 -> z of the reconstructed volume).
class SquareResampler {
public:
    explicit SquareResampler(std::size_t n);
    std::size_t size() const { return n_; }
    template <class T>
    void forward(const T* in, T* out) const {
        apply(fwd_, in, out);
    }
    template <class T>
    void inverse(const T* in, T* out) const {
        apply(inv_, in, out);
    }

private:
    struct Sparse {
        std::vector<std::size_t> start;  // n + 1 row offsets
        std::vector<std::size_t> col;
        std::vector<float> w;
    };
    template <class T>
    void apply(const Sparse& s, const T* in, T* out) const {
        for (std::size_t k = 0; k < n_; ++k) {
            T acc = T(0);
            for (std::size_t e = s.start[k]; e < s.start[k + 1]; ++e) acc += in[s.col[e]] * s.w[e];
            out[k] = acc;
        }
    }
    std::size_t n_;
    Sparse fwd_, inv_;
};

}  // namespace nlos::recon
