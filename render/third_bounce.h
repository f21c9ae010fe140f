// The deterministic third-bounce estimator (render.estimator "deterministic", and the third bounce
// of "auto"): the measurement equation's third bounce (docs/design.md, "What H means")
//
//   H3(x_p, x_c, bin) = sum over triangles of the integral over {y: t(y) in bin} of
//                       (rho_w/pi) cos_p cos_y / r_p^2 f(wi, wo) cos_y' cos_c / r_c^2 (rho_w/pi) V dA
//
// integrated over every triangle of the scene (the hidden ones and the wall's: on a non-planar
// wall, light from one part of the wall to another is third-bounce light) by adaptive
// subdivision, not sampled. Per (laser point, sensor point) pair and triangle:
//
// - Culling: a triangle whose plane puts the two spots on different sides, or behind its one-sided
//   face, or that lies wholly behind (or in) the wall plane of either spot, adds nothing.
// - Coarse pieces: a triangle is split 4 ways at its edge midpoints until, on every piece, the
//   integrand (visibility included) is integrated within the tolerance: the degree-1 rule on the
//   vertices and the degree-2 rule on the edge midpoints agree to tol (|Q6| + the pair's mean
//   integrand times the piece's area); its diameter is at most 0.05 of its distance to either spot
//   (an occluder or a shadow of more than ~3 degrees is seen by some sample: a smaller one may be
//   missed, as a shadow corner inside a 0.1-rad piece was in the occluder test); and, where the
//   visibility of its six points differs (silhouettes, occluders, self-shadow), its diameter is at
//   most 8 sqrt(tol) bin widths (and the two rules, which cannot agree across a shadow edge, are not
//   asked to). Visibility is two Embree shadow rays per point, one from each spot (one in a
//   confocal scan, whose two legs are the same segment); the triangles that share a vertex or an
//   edge share its rays, and a split evaluates nine new points. Triangles and pieces whose path
//   lengths all fall outside the time window (the spots' distances to them bound it below, its
//   vertices above) are skipped before their rays.
// - On an accepted piece the integrand is the quadratic through its six values; its integral is
//   the edge-midpoint rule. Time bins: the piece is split again by path length alone (no rays)
//   until each sub-piece lies in one bin (its whole value goes there) or its path length is linear
//   to within tol/2 of a bin width (then it is cut along the bin edges of that linear path length,
//   exactly, and each part takes the quadratic's value at its centroid times its area). A linear
//   path length that is off by e moves at most e / dt of a bin's value into its neighbour. Fourier
//   output: each sub-piece with a path length linear to within tol / (2 pi f_max) contributes
//   value x the exact mean of exp(-i 2 pi f t) over it (linear t).
//
// The result depends only on the scene, the scan and the options: each pair is integrated alone,
// in a fixed order, so the output is bit-identical for any thread count.
#pragma once
#include <cstdint>

#include "render/config.h"
#include "render/integrator.h"
#include "render/scene.h"

namespace nlos::render {

struct ThirdBounceStats {
    std::uint64_t pieces = 0;  // coarse pieces integrated (rays were cast at their points)
    std::uint64_t rays = 0;    // shadow rays
    double seconds = 0;
};

// Adds the third bounce of laser points [res.laser_begin, res.laser_begin + res.lasers) to slot 0
// of `res` (allocated by the caller for `opt`): time bins of opt.delta_t from opt.t_start, or the
// Fourier coefficients at opt.frequencies; wall legs and device falloff as the options say.
// `tolerance` is the relative error aimed at (render.tolerance).
ThirdBounceStats integrate_third_bounce(const Scene& scene, const ScanGeometry& scan, const IntegratorOptions& opt,
                                        double tolerance, IntegratorResult& res);

}  // namespace nlos::render
