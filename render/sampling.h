// Random numbers and sample warps. Randomness is a pure function of (seed, scan point, sample
// index): PCG32 with the state from hash(seed, point) and the sample index as its stream.
#pragma once
#include <cmath>
#include <cstdint>

#include "core/units.h"
#include "core/vec.h"

namespace nlos::render {

inline std::uint64_t mix64(std::uint64_t x) {  // splitmix64 finaliser
    x += 0x9E3779B97F4A7C15ULL;
    x = (x ^ (x >> 30)) * 0xBF58476D1CE4E5B9ULL;
    x = (x ^ (x >> 27)) * 0x94D049BB133111EBULL;
    return x ^ (x >> 31);
}
inline std::uint64_t hash_seed_point(std::uint64_t seed, std::uint64_t point) {
    return mix64(mix64(seed) ^ (point * 0xD1B54A32D192ED03ULL));
}

class Pcg32 {
public:
    Pcg32(std::uint64_t initstate, std::uint64_t stream) {
        inc_ = (stream << 1u) | 1u;
        state_ = 0;
        next();
        state_ += initstate;
        next();
    }
    std::uint32_t next() {
        std::uint64_t old = state_;
        state_ = old * 6364136223846793005ULL + inc_;
        std::uint32_t xorshifted = static_cast<std::uint32_t>(((old >> 18u) ^ old) >> 27u);
        std::uint32_t rot = static_cast<std::uint32_t>(old >> 59u);
        return (xorshifted >> rot) | (xorshifted << ((-rot) & 31));
    }
    // Uniform in [0, 1) with 53 random bits.
    double uniform() {
        std::uint64_t a = next(), b = next();
        return static_cast<double>(((a << 21) ^ b) & ((1ULL << 53) - 1)) * (1.0 / 9007199254740992.0);
    }

private:
    std::uint64_t state_, inc_;
};

// The R2 low-discrepancy sequence (Roberts 2018), rotated by (r0, r1) (Cranley-Patterson): the
// rotation from the seed makes each run an independent randomised-QMC estimate.
inline void r2_point(std::uint64_t i, double r0, double r1, double& u0, double& u1) {
    constexpr double a1 = 0.7548776662466927;  // 1/g, g the plastic number
    constexpr double a2 = 0.5698402909980532;  // 1/g^2
    double x = r0 + a1 * static_cast<double>(i % (1ULL << 52));
    double y = r1 + a2 * static_cast<double>(i % (1ULL << 52));
    u0 = x - std::floor(x);
    u1 = y - std::floor(y);
}

// Orthonormal basis around unit n (Duff et al. 2017).
inline void basis(const Vec3& n, Vec3& t, Vec3& b) {
    double s = std::copysign(1.0, n.z);
    double a = -1.0 / (s + n.z);
    double c = n.x * n.y * a;
    t = Vec3(1 + s * n.x * n.x * a, s * c, -s * n.x);
    b = Vec3(c, s + n.y * n.y * a, -n.y);
}

// Cosine-distributed direction around n; pdf = cos / pi per steradian.
inline Vec3 cosine_direction(const Vec3& n, double u0, double u1) {
    double r = std::sqrt(u0), phi = 2 * kPi * u1;
    double x = r * std::cos(phi), y = r * std::sin(phi), z = std::sqrt(std::max(0.0, 1 - u0));
    Vec3 t, b;
    basis(n, t, b);
    return t * x + b * y + n * z;
}

}  // namespace nlos::render
