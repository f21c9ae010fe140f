// The Hann taper every windowed spectrum in analysis/ uses: sample i of n, centred on cell centres.
// Its spectrum falls to half its peak exactly one bin off a line (the bound the MTF tests use).
// And the windowed cube those spectra transform.
#pragma once
#include <cmath>
#include <cstddef>

#include <tbb/blocked_range.h>
#include <tbb/parallel_for.h>

#include "core/fft.h"
#include "core/units.h"
#include "core/vec.h"

namespace nlos::analysis {

inline double hann(std::size_t i, std::size_t n) { return 0.5 - 0.5 * std::cos(2 * kPi * (i + 0.5) / n); }

// Fills the n x n x n cube `buf` (C order, [ix][iy][iz]) with sample(d, tx, ty, tz): d the offset of
// voxel (ix, iy, iz)'s centre from the cube's centre, ((i + 0.5 - n/2) voxel per axis), and tx, ty,
// tz the Hann tapers hann(ix, n), hann(iy, n), hann(iz, n), which sample() applies to its value.
// TBB over x slabs; sample() runs on any thread.
template <class Sample>
void fill_windowed_cube(FftBuffer& buf, std::size_t n, double voxel, const Sample& sample) {
    tbb::parallel_for(tbb::blocked_range<std::size_t>(0, n), [&](const tbb::blocked_range<std::size_t>& r) {
        for (std::size_t ix = r.begin(); ix < r.end(); ++ix)
            for (std::size_t iy = 0; iy < n; ++iy)
                for (std::size_t iz = 0; iz < n; ++iz) {
                    Vec3 d((ix + 0.5 - 0.5 * n) * voxel, (iy + 0.5 - 0.5 * n) * voxel, (iz + 0.5 - 0.5 * n) * voxel);
                    buf[(ix * n + iy) * n + iz] = sample(d, hann(ix, n), hann(iy, n), hann(iz, n));
                }
    });
}

}  // namespace nlos::analysis
