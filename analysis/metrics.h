// Scores of a reconstruction against ground truth. The metric functions work on plain arrays
// (images indexed ix * ny + iy, as core/image.h's front_projection), so they are testable without
// a renderer; score_volume reads the renderer's ground truth (scene_info.ground_truth: 'depth'
// X x Y with -1 where empty, 'normals' X x Y x 3, 'albedo' X x Y, orthographic along the wall
// normal over 'extent', pixel centres) and scores a Volume against it.
#pragma once
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/volume.h"

namespace nlos::analysis {

struct DepthError {
    double rmse = 0, mae = 0, median = 0;  // metres over the mask
    std::size_t count = 0;                 // pixels scored
    double coverage = 0;                   // scored pixels / pixels with ground truth
};
// Pixels are scored where gt >= 0 (the ground truth's hit mask) and est >= 0 and finite (the
// estimate's own mask, e.g. a thresholded depth map). InputError on size mismatch.
DepthError depth_error(const std::vector<float>& est, const std::vector<float>& gt);

// Peak signal-to-noise ratio, 10 log10(peak^2 / MSE); +infinity for identical images.
double psnr(const std::vector<float>& a, const std::vector<float>& b, double peak = 1.0);
// Mean structural similarity (Wang et al. 2004): Gaussian window sigma 1.5 truncated at 5 pixels,
// K1 = 0.01, K2 = 0.03, dynamic range `peak`; windows are renormalised at the borders.
double ssim(const std::vector<float>& a, const std::vector<float>& b, std::size_t nx, std::size_t ny,
            double peak = 1.0);
// Intersection over union of two shapes: the estimate's pixels at or above `level` of its maximum
// against the ground truth's pixels above zero. A shape score where SSIM is a texture one: what
// stays below the level (noise under half the peak, the usual state of a noisy reconstruction's
// background) leaves it unchanged, while blur that spreads the shape past its outline, or noise
// peaks that pass the level, lower it. An estimate without a positive maximum has an empty shape;
// two empty shapes score 1.
constexpr double kShapeIouLevel = 0.5;
double shape_iou(const std::vector<float>& est, const std::vector<float>& gt, double level = kShapeIouLevel);
// Zero-mean normalised cross-correlation of two images over the pixels where `mask` is nonzero
// (every pixel when it is empty): sum (a - mean a)(b - mean b) / sqrt(sum (a - mean a)^2 sum (b -
// mean b)^2), in [-1, 1]; 0 when either image is constant there. Blind to scale and offset, so a
// floor left under the shape or a method's overall gain do not change it; noise and blur do.
double ncc(const std::vector<float>& a, const std::vector<float>& b, const std::vector<char>& mask = {});
// Divides by the maximum (all-zero stays zero); negative values clamp to 0.
std::vector<float> normalized(const std::vector<float>& v);

// One group of a bar chart: `bars` bars of width `width` separated by gaps of the same width,
// bars along y (centred at y, of `length`), the first bar's left edge at x_left.
struct BarGroup {
    double width = 0, x_left = 0, y = 0, length = 0;
    int bars = 3;
};
// Groups laid out as scenes/generators.h's bars_scene (unrotated, centred at cx, cy).
std::vector<BarGroup> bar_chart_groups(const std::vector<double>& widths, int bars, double length, double group_gap,
                                       double cx, double cy);
// Dip between bars: 1 - (largest gap value) / (smallest bar value) of the group's profile (image
// averaged over the central half of the bar length, bilinear on the axes). Resolved when the dip
// reaches the Rayleigh criterion's 0.265.
double bar_dip(const std::vector<float>& img, const std::vector<double>& x, const std::vector<double>& y,
               const BarGroup& g);
constexpr double kRayleighDip = 0.265;
// Smallest width among the groups whose dip reaches `dip`; -1 when none is resolved.
double resolved_line_width(const std::vector<float>& img, const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<BarGroup>& groups, double dip = kRayleighDip);

// Ground-truth maps on their own pixel grid (axes in the wall frame).
struct GroundTruthMaps {
    std::vector<double> x, y;
    std::vector<float> depth, albedo;  // -1 where empty
};
// Reads scene_info.ground_truth (or the ground_truth object itself); InputError naming `where`
// and the field for missing or ragged arrays.
GroundTruthMaps parse_ground_truth(const nlohmann::json& j, const std::string& where);
// The ground truth's albedo (0 where nothing is hit) resampled onto the grid x, y (ascending, evenly
// spaced, as a volume's axes): a point's value is the mean of the ground-truth pixels whose centres
// lie in its cell (half a spacing to each side), bilinear at the point where the cell holds none.
// inside[i] is 1 where the point lies within the ground truth's extent (its outer pixels' edges).
std::vector<float> albedo_on_grid(const GroundTruthMaps& gt, const std::vector<double>& x, const std::vector<double>& y,
                                  std::vector<char>& inside);

struct VolumeScore {
    DepthError depth;
    double psnr = 0, ssim = 0;
    double iou = 0;                                     // shape_iou at half the peak
    double resolved_width = -1;                         // only with bar groups
    std::vector<float> est_image, gt_image, est_depth;  // on the ground truth's grid
    bool wall_frame = false;                   // a perspective volume, scored on core/volume.h's wall_frame resampling
    std::size_t scored_nx = 0, scored_ny = 0;  // lateral samples of the volume as scored
    // ncc of the front view (max over z) on the volume's own x, y (as scored) with the ground
    // truth's albedo resampled onto them (albedo_on_grid), over the points inside its extent.
    double ncc = 0;
};
// Front projection and depth map of v (depth masked where the maximum is below depth_threshold of
// the global maximum), resampled (bilinear) onto the ground truth's grid; the ground truth image is
// the albedo where the depth map has a hit, 0 elsewhere, both normalised to a peak of 1. A
// perspective volume (info.perspective.scale, rsd-perspective) is first resampled onto shared
// wall-frame axes (core/volume.h's wall_frame, cropped to the ground truth's extent), so each
// plane is scored at its true lateral positions.
VolumeScore score_volume(const Volume& v, const GroundTruthMaps& gt, double depth_threshold = 0.2,
                         const std::vector<BarGroup>& bars = {});

}  // namespace nlos::analysis
