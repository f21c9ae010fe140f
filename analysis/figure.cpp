#include "analysis/figure.h"

#include <algorithm>
#include <cmath>
#include <fstream>

#include "core/atomic_file.h"
#include "core/error.h"
#include "core/image.h"

namespace nlos::analysis {

void write_json_figure(const std::string& path, const nlohmann::json& j) {
    AtomicOutput out(path);
    {
        std::ofstream f(out.temp_path());
        if (!f) throw InputError(path, "cannot write");
        f << j.dump(1) << "\n";
        if (!f) throw Error(path + ": write failed");
    }
    out.commit();
}

nlohmann::json json_number(double v) { return std::isfinite(v) ? nlohmann::json(v) : nlohmann::json(nullptr); }

namespace {

// A perceptually ordered dark-to-bright map (five stops, close to matplotlib's inferno).
void colour(double t, float* rgb) {
    static const float stops[5][3] = {
        {0.0f, 0.0f, 0.02f}, {0.34f, 0.06f, 0.43f}, {0.73f, 0.21f, 0.33f}, {0.98f, 0.55f, 0.04f}, {0.99f, 1.0f, 0.64f}};
    t = std::clamp(t, 0.0, 1.0) * 4;
    int i = std::min(3, static_cast<int>(t));
    double f = t - i;
    for (int c = 0; c < 3; ++c) rgb[c] = float((1 - f) * stops[i][c] + f * stops[i + 1][c]);
}

}  // namespace

void write_map_png(const std::string& path, const std::vector<float>& v, std::size_t width, std::size_t height,
                   double log_decades) {
    if (v.size() != width * height || v.empty()) throw Error(path + ": map size mismatch");
    double mx = 0;
    for (float x : v)
        if (std::isfinite(x)) mx = std::max(mx, double(x));
    // Small maps are enlarged (nearest neighbour, each axis) to about 384 pixels.
    std::size_t ux = std::max<std::size_t>(1, 384 / width), uy = std::max<std::size_t>(1, 384 / height);
    std::size_t W = width * ux, H = height * uy;
    std::vector<float> rgb(3 * W * H);
    for (std::size_t r = 0; r < H; ++r)
        for (std::size_t c = 0; c < W; ++c) {
            float x = v[(r / uy) * width + c / ux];
            double t = (mx > 0 && std::isfinite(x)) ? std::max(0.0, double(x)) / mx : 0;
            if (log_decades > 0) t = t > 0 ? std::max(0.0, 1 + std::log10(t) / log_decades) : 0;
            colour(t, &rgb[3 * (r * W + c)]);
        }
    write_image_rgb(path, rgb, W, H);
}

void write_plot_png(const std::string& path, const std::vector<PlotSeries>& series, double x_min, double x_max,
                    double y_min, double y_max, std::size_t width, std::size_t height) {
    if (!(x_max > x_min) || !(y_max > y_min)) throw Error(path + ": empty plot range");
    std::vector<float> rgb(3 * width * height, 1.0f);
    const long m = 20;  // margin (pixels)
    auto put = [&](long px, long py, float r, float g, float b) {
        if (px < 0 || py < 0 || px >= long(width) || py >= long(height)) return;
        float* p = &rgb[3 * (std::size_t(py) * width + std::size_t(px))];
        p[0] = r;
        p[1] = g;
        p[2] = b;
    };
    long w = long(width) - 2 * m, h = long(height) - 2 * m;
    for (int k = 0; k <= 10; ++k) {
        float c = (k == 0 || k == 10) ? 0.0f : 0.88f;
        for (long i = 0; i <= w; ++i) put(m + i, m + h * k / 10, c, c, c);
        for (long j = 0; j <= h; ++j) put(m + w * k / 10, m + j, c, c, c);
    }
    auto to_px = [&](double x, double y, double& px, double& py) {
        px = m + (x - x_min) / (x_max - x_min) * w;
        py = m + h - (y - y_min) / (y_max - y_min) * h;
    };
    for (auto& s : series) {
        for (std::size_t i = 0; i + 1 < s.x.size() && i + 1 < s.y.size(); ++i) {
            if (!std::isfinite(s.y[i]) || !std::isfinite(s.y[i + 1])) continue;
            double x0, y0, x1, y1;
            to_px(s.x[i], std::clamp(s.y[i], y_min, y_max), x0, y0);
            to_px(s.x[i + 1], std::clamp(s.y[i + 1], y_min, y_max), x1, y1);
            int steps = int(std::max(std::abs(x1 - x0), std::abs(y1 - y0))) + 1;
            for (int k = 0; k <= steps; ++k) {
                double px = x0 + (x1 - x0) * k / steps, py = y0 + (y1 - y0) * k / steps;
                for (int dx = -1; dx <= 1; ++dx)
                    for (int dy = -1; dy <= 1; ++dy)
                        put(long(std::lround(px)) + dx, long(std::lround(py)) + dy, s.r, s.g, s.b);
            }
        }
    }
    write_image_rgb(path, rgb, width, height);
}

}  // namespace nlos::analysis
