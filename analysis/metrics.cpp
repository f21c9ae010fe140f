#include "analysis/metrics.h"

#include <algorithm>
#include <cmath>

#include "core/error.h"
#include "core/image.h"

namespace nlos::analysis {

DepthError depth_error(const std::vector<float>& est, const std::vector<float>& gt) {
    if (est.size() != gt.size()) throw InputError("depth", "estimate and ground truth differ in size");
    DepthError e;
    std::vector<double> ad;
    std::size_t with_gt = 0;
    double ss = 0, sa = 0;
    for (std::size_t i = 0; i < gt.size(); ++i) {
        if (!(gt[i] >= 0)) continue;
        ++with_gt;
        if (!(est[i] >= 0) || !std::isfinite(est[i])) continue;
        double d = double(est[i]) - double(gt[i]);
        ss += d * d;
        sa += std::abs(d);
        ad.push_back(std::abs(d));
    }
    e.count = ad.size();
    e.coverage = with_gt ? double(e.count) / with_gt : 0;
    if (e.count) {
        e.rmse = std::sqrt(ss / e.count);
        e.mae = sa / e.count;
        std::nth_element(ad.begin(), ad.begin() + ad.size() / 2, ad.end());
        e.median = ad[ad.size() / 2];
    } else {
        e.rmse = e.mae = e.median = std::numeric_limits<double>::quiet_NaN();
    }
    return e;
}

double psnr(const std::vector<float>& a, const std::vector<float>& b, double peak) {
    if (a.size() != b.size() || a.empty()) throw InputError("psnr", "images differ in size or are empty");
    double mse = 0;
    for (std::size_t i = 0; i < a.size(); ++i) {
        double d = double(a[i]) - double(b[i]);
        mse += d * d;
    }
    mse /= a.size();
    if (mse == 0) return std::numeric_limits<double>::infinity();
    return 10 * std::log10(peak * peak / mse);
}

std::vector<float> normalized(const std::vector<float>& v) {
    float mx = 0;
    for (float x : v)
        if (std::isfinite(x)) mx = std::max(mx, x);
    std::vector<float> out(v.size(), 0.0f);
    if (mx > 0)
        for (std::size_t i = 0; i < v.size(); ++i) out[i] = std::isfinite(v[i]) ? std::max(0.0f, v[i] / mx) : 0.0f;
    return out;
}

namespace {

// Separable Gaussian filter with weights renormalised where the window leaves the image.
std::vector<double> gauss_filter(const std::vector<double>& in, std::size_t nx, std::size_t ny) {
    const int r = 5;
    const double sigma = 1.5;
    double w[2 * r + 1];
    for (int k = -r; k <= r; ++k) w[k + r] = std::exp(-0.5 * k * k / (sigma * sigma));
    // One pass along y (along_x false) or x: dst = src filtered along that axis.
    auto pass = [&](const std::vector<double>& src, std::vector<double>& dst, bool along_x) {
        const long n = long(along_x ? nx : ny);
        for (std::size_t ix = 0; ix < nx; ++ix)
            for (std::size_t iy = 0; iy < ny; ++iy) {
                double s = 0, ws = 0;
                for (int k = -r; k <= r; ++k) {
                    long j = long(along_x ? ix : iy) + k;
                    if (j < 0 || j >= n) continue;
                    s += w[k + r] * src[along_x ? j * ny + iy : ix * ny + j];
                    ws += w[k + r];
                }
                dst[ix * ny + iy] = s / ws;
            }
    };
    std::vector<double> tmp(in.size()), out(in.size());
    pass(in, tmp, false);
    pass(tmp, out, true);
    return out;
}

double bilinear(const std::vector<float>& img, const std::vector<double>& x, const std::vector<double>& y, double px,
                double py) {
    std::size_t nx = x.size(), ny = y.size();
    auto locate = [](const std::vector<double>& a, double p, std::size_t& i, double& t) {
        if (a.size() == 1) {
            i = 0;
            t = 0;
            return std::abs(p - a[0]) < 1e-12;
        }
        double h = (a.back() - a.front()) / (a.size() - 1);
        double u = (p - a.front()) / h;
        if (u < 0 || u > a.size() - 1) return false;
        i = std::min(static_cast<std::size_t>(u), a.size() - 2);
        t = u - i;
        return true;
    };
    std::size_t i, j;
    double tx, ty;
    if (!locate(x, px, i, tx) || !locate(y, py, j, ty)) return 0;
    auto at = [&](std::size_t a, std::size_t b) { return double(img[std::min(a, nx - 1) * ny + std::min(b, ny - 1)]); };
    return (1 - tx) * ((1 - ty) * at(i, j) + ty * at(i, j + 1)) +
           tx * ((1 - ty) * at(i + 1, j) + ty * at(i + 1, j + 1));
}

}  // namespace

double ssim(const std::vector<float>& a, const std::vector<float>& b, std::size_t nx, std::size_t ny, double peak) {
    if (a.size() != nx * ny || b.size() != nx * ny || a.empty()) throw InputError("ssim", "image size mismatch");
    std::size_t n = a.size();
    std::vector<double> x(n), y(n), xx(n), yy(n), xy(n);
    for (std::size_t i = 0; i < n; ++i) {
        x[i] = a[i];
        y[i] = b[i];
        xx[i] = x[i] * x[i];
        yy[i] = y[i] * y[i];
        xy[i] = x[i] * y[i];
    }
    auto mx = gauss_filter(x, nx, ny), my = gauss_filter(y, nx, ny);
    auto sxx = gauss_filter(xx, nx, ny), syy = gauss_filter(yy, nx, ny), sxy = gauss_filter(xy, nx, ny);
    double c1 = (0.01 * peak) * (0.01 * peak), c2 = (0.03 * peak) * (0.03 * peak);
    double s = 0;
    for (std::size_t i = 0; i < n; ++i) {
        double vx = sxx[i] - mx[i] * mx[i], vy = syy[i] - my[i] * my[i], cxy = sxy[i] - mx[i] * my[i];
        s += ((2 * mx[i] * my[i] + c1) * (2 * cxy + c2)) / ((mx[i] * mx[i] + my[i] * my[i] + c1) * (vx + vy + c2));
    }
    return s / n;
}

std::vector<BarGroup> bar_chart_groups(const std::vector<double>& widths, int bars, double length, double group_gap,
                                       double cx, double cy) {
    if (widths.empty() || bars < 1) throw InputError("bars", "need at least one group of one bar");
    double total = 0;
    for (std::size_t g = 0; g < widths.size(); ++g) total += (2 * bars - 1) * widths[g] + (g ? group_gap : 0);
    std::vector<BarGroup> out;
    double x = cx - 0.5 * total;
    for (double w : widths) {
        out.push_back({w, x, cy, length, bars});
        x += (2 * bars - 1) * w + group_gap;
    }
    return out;
}

double bar_dip(const std::vector<float>& img, const std::vector<double>& x, const std::vector<double>& y,
               const BarGroup& g) {
    if (img.size() != x.size() * y.size()) throw InputError("bars", "image size does not match its axes");
    if (g.bars < 2) return 0;
    auto profile = [&](double px) {
        const int ns = 9;
        double s = 0;
        for (int k = 0; k < ns; ++k) s += bilinear(img, x, y, px, g.y + g.length * (-0.25 + 0.5 * k / (ns - 1)));
        return s / ns;
    };
    double bar_min = 1e300, gap_max = 0;
    for (int b = 0; b < g.bars; ++b) bar_min = std::min(bar_min, profile(g.x_left + (2 * b + 0.5) * g.width));
    for (int b = 0; b + 1 < g.bars; ++b) gap_max = std::max(gap_max, profile(g.x_left + (2 * b + 1.5) * g.width));
    if (!(bar_min > 0)) return 0;
    return 1 - gap_max / bar_min;
}

double resolved_line_width(const std::vector<float>& img, const std::vector<double>& x, const std::vector<double>& y,
                           const std::vector<BarGroup>& groups, double dip) {
    double best = -1;
    for (auto& g : groups)
        if (bar_dip(img, x, y, g) >= dip && (best < 0 || g.width < best)) best = g.width;
    return best;
}

GroundTruthMaps parse_ground_truth(const nlohmann::json& j0, const std::string& where) {
    const nlohmann::json& j = j0.contains("ground_truth") ? j0["ground_truth"] : j0;
    if (!j.is_object()) throw InputError(where, "scene_info.ground_truth missing");
    for (const char* k : {"depth", "albedo"})
        if (!j.contains(k) || !j[k].is_array() || j[k].empty() || !j[k][0].is_array())
            throw InputError(where, std::string("scene_info.ground_truth.") + k + ": missing or not an X x Y array");
    std::size_t nx = j["depth"].size(), ny = j["depth"][0].size();
    GroundTruthMaps g;
    auto read = [&](const char* k, std::vector<float>& out) {
        const auto& a = j[k];
        if (a.size() != nx) throw InputError(where, std::string("scene_info.ground_truth.") + k + ": ragged array");
        out.resize(nx * ny);
        for (std::size_t i = 0; i < nx; ++i) {
            if (!a[i].is_array() || a[i].size() != ny)
                throw InputError(where, std::string("scene_info.ground_truth.") + k + ": ragged array");
            for (std::size_t jj = 0; jj < ny; ++jj) {
                if (!a[i][jj].is_number())
                    throw InputError(where, std::string("scene_info.ground_truth.") + k + ": not a number");
                out[i * ny + jj] = a[i][jj].get<float>();
            }
        }
    };
    read("depth", g.depth);
    read("albedo", g.albedo);
    double su = 1, sv = 1;
    if (j.contains("extent") && j["extent"].is_array() && j["extent"].size() == 2) {
        const auto& e = j["extent"];
        if (!e[0].is_number() || !e[1].is_number())
            throw InputError(where, "scene_info.ground_truth.extent: two numbers expected");
        su = e[0].get<double>();
        sv = e[1].get<double>();
        if (!(std::isfinite(su) && std::isfinite(sv) && su > 0 && sv > 0))
            throw InputError(where, "scene_info.ground_truth.extent: two positive finite sizes expected");
    } else {
        throw InputError(where, "scene_info.ground_truth.extent: missing (the [u, v] size the maps cover)");
    }
    for (std::size_t i = 0; i < nx; ++i) g.x.push_back(((i + 0.5) / nx - 0.5) * su);
    for (std::size_t i = 0; i < ny; ++i) g.y.push_back(((i + 0.5) / ny - 0.5) * sv);
    return g;
}

double shape_iou(const std::vector<float>& est, const std::vector<float>& gt, double level) {
    if (est.size() != gt.size()) throw InputError("metrics", "shape_iou: image sizes differ");
    float peak = 0;
    for (float v : est)
        if (v > peak) peak = v;
    const double cut = level * peak;
    std::size_t both = 0, either = 0;
    for (std::size_t i = 0; i < est.size(); ++i) {
        const bool a = peak > 0 && est[i] >= cut, b = gt[i] > 0;
        both += a && b;
        either += a || b;
    }
    return either == 0 ? 1.0 : static_cast<double>(both) / static_cast<double>(either);
}

double ncc(const std::vector<float>& a, const std::vector<float>& b, const std::vector<char>& mask) {
    if (a.size() != b.size() || (!mask.empty() && mask.size() != a.size()))
        throw InputError("metrics", "ncc: image sizes differ");
    double n = 0, sa = 0, sb = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (mask.empty() || mask[i]) {
            n += 1;
            sa += a[i];
            sb += b[i];
        }
    if (n < 2) return 0;
    const double ma = sa / n, mb = sb / n;
    double sab = 0, saa = 0, sbb = 0;
    for (std::size_t i = 0; i < a.size(); ++i)
        if (mask.empty() || mask[i]) {
            const double da = a[i] - ma, db = b[i] - mb;
            sab += da * db;
            saa += da * da;
            sbb += db * db;
        }
    if (!(saa > 0 && sbb > 0)) return 0;
    return sab / std::sqrt(saa * sbb);
}

std::vector<float> albedo_on_grid(const GroundTruthMaps& gt, const std::vector<double>& x, const std::vector<double>& y,
                                  std::vector<char>& inside) {
    const std::size_t gx = gt.x.size(), gy = gt.y.size(), nx = x.size(), ny = y.size();
    if (gt.albedo.size() != gx * gy || gt.depth.size() != gx * gy)
        throw InputError("metrics", "ground truth maps do not match their axes");
    std::vector<float> img(gx * gy, 0.0f);
    for (std::size_t k = 0; k < img.size(); ++k)
        if (gt.depth[k] >= 0) img[k] = std::max(0.0f, gt.albedo[k]);
    // The cell of grid point i along an axis: [a_i - h/2, a_i + h/2) (one point: the whole axis).
    auto cell_of = [](const std::vector<double>& a, double p) -> long {
        if (a.size() == 1) return 0;
        const double h = (a.back() - a.front()) / static_cast<double>(a.size() - 1);
        const double u = std::floor((p - a.front()) / h + 0.5);
        return u >= 0 && u < static_cast<double>(a.size()) ? static_cast<long>(u) : -1;
    };
    std::vector<double> sum(nx * ny, 0.0);
    std::vector<std::size_t> count(nx * ny, 0);
    std::vector<long> cx(gx), cy(gy);
    for (std::size_t i = 0; i < gx; ++i) cx[i] = cell_of(x, gt.x[i]);
    for (std::size_t j = 0; j < gy; ++j) cy[j] = cell_of(y, gt.y[j]);
    for (std::size_t i = 0; i < gx; ++i)
        for (std::size_t j = 0; j < gy; ++j)
            if (cx[i] >= 0 && cy[j] >= 0) {
                const std::size_t c = static_cast<std::size_t>(cx[i]) * ny + static_cast<std::size_t>(cy[j]);
                sum[c] += img[i * gy + j];
                ++count[c];
            }
    auto half = [](const std::vector<double>& a) {
        return a.size() > 1 ? 0.5 * (a.back() - a.front()) / static_cast<double>(a.size() - 1) : 0.0;
    };
    const double hgx = half(gt.x), hgy = half(gt.y);
    std::vector<float> out(nx * ny, 0.0f);
    inside.assign(nx * ny, 0);
    for (std::size_t i = 0; i < nx; ++i)
        for (std::size_t j = 0; j < ny; ++j) {
            const std::size_t c = i * ny + j;
            inside[c] = x[i] >= gt.x.front() - hgx && x[i] <= gt.x.back() + hgx && y[j] >= gt.y.front() - hgy &&
                        y[j] <= gt.y.back() + hgy;
            out[c] = count[c] ? static_cast<float>(sum[c] / static_cast<double>(count[c]))
                              : static_cast<float>(bilinear(img, gt.x, gt.y, x[i], y[j]));
        }
    return out;
}

VolumeScore score_volume(const Volume& v0, const GroundTruthMaps& gt, double depth_threshold,
                         const std::vector<BarGroup>& bars) {
    if (v0.voxels() == 0) throw InputError("volume", "empty volume");
    // A perspective volume's planes have their own lateral axes: score them at their true positions.
    VolumeScore s;
    s.wall_frame = !lateral_scale(v0).empty();
    Volume resampled;
    if (s.wall_frame && !gt.x.empty() && !gt.y.empty())
        resampled = wall_frame(v0, gt.x.front(), gt.x.back(), gt.y.front(), gt.y.back());
    else if (s.wall_frame)
        resampled = wall_frame(v0);
    const Volume& v = s.wall_frame ? resampled : v0;
    s.scored_nx = v.nx();
    s.scored_ny = v.ny();
    std::vector<float> maxv, depth;
    front_projection(v, maxv, depth);
    {
        std::vector<char> inside;
        const std::vector<float> truth = albedo_on_grid(gt, v.x, v.y, inside);
        s.ncc = ncc(maxv, truth, inside);
    }
    float peak = 0;
    for (float m : maxv) peak = std::max(peak, m);
    for (std::size_t i = 0; i < depth.size(); ++i)
        if (!(maxv[i] >= depth_threshold * peak) || peak <= 0) depth[i] = -1;
    std::size_t nx = gt.x.size(), ny = gt.y.size();
    s.est_image.assign(nx * ny, 0.0f);
    s.est_depth.assign(nx * ny, -1.0f);
    s.gt_image.assign(nx * ny, 0.0f);
    double xlo = v.x.front(), xhi = v.x.back(), ylo = v.y.front(), yhi = v.y.back();
    for (std::size_t i = 0; i < nx; ++i)
        for (std::size_t j = 0; j < ny; ++j) {
            double px = gt.x[i], py = gt.y[j];
            std::size_t k = i * ny + j;
            if (gt.depth[k] >= 0) s.gt_image[k] = std::max(0.0f, gt.albedo[k]);
            if (px < xlo || px > xhi || py < ylo || py > yhi) continue;
            s.est_image[k] = static_cast<float>(bilinear(maxv, v.x, v.y, px, py));
            // Depth: nearest voxel column (interpolating across a masked edge would invent depths).
            auto nearest = [](const std::vector<double>& a, double p) {
                return static_cast<std::size_t>(std::lower_bound(a.begin(), a.end(), p) - a.begin());
            };
            std::size_t ix = std::min(nearest(v.x, px), v.nx() - 1), iy = std::min(nearest(v.y, py), v.ny() - 1);
            if (ix > 0 && std::abs(v.x[ix - 1] - px) < std::abs(v.x[ix] - px)) --ix;
            if (iy > 0 && std::abs(v.y[iy - 1] - py) < std::abs(v.y[iy] - py)) --iy;
            s.est_depth[k] = depth[ix * v.ny() + iy];
        }
    s.est_image = normalized(s.est_image);
    s.gt_image = normalized(s.gt_image);
    s.depth = depth_error(s.est_depth, gt.depth);
    s.psnr = psnr(s.est_image, s.gt_image);
    s.ssim = ssim(s.est_image, s.gt_image, nx, ny);
    s.iou = shape_iou(s.est_image, s.gt_image);
    if (!bars.empty()) s.resolved_width = resolved_line_width(s.est_image, gt.x, gt.y, bars);
    return s;
}

}  // namespace nlos::analysis
