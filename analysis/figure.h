// Figure output for the analysis tools: JSON figures (data beside its axes and units) and PNG
// pictures (false-colour maps and simple line plots), all written atomically.
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace nlos::analysis {

// Writes j (pretty-printed) atomically. Non-finite numbers must be mapped by the caller
// (json_number does it).
void write_json_figure(const std::string& path, const nlohmann::json& j);
// A number for JSON: +-inf and NaN become null.
nlohmann::json json_number(double v);

// False-colour map of v (row-major, width x height, row 0 at the top), scaled to [0, max]
// (log10 over `log_decades` below the max when log_decades > 0); small maps are enlarged.
void write_map_png(const std::string& path, const std::vector<float>& v, std::size_t width, std::size_t height,
                   double log_decades = 0);

struct PlotSeries {
    std::vector<double> x, y;
    float r = 0, g = 0, b = 0;
};
// Line plot on a white canvas with a frame and light grid (ten divisions) over
// [x_min, x_max] x [y_min, y_max]; no text: the JSON beside it carries axes and labels.
void write_plot_png(const std::string& path, const std::vector<PlotSeries>& series, double x_min, double x_max,
                    double y_min, double y_max, std::size_t width = 640, std::size_t height = 400);

}  // namespace nlos::analysis
