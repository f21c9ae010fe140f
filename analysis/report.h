// The `nlos analyze` reports: each runs one analysis from plain options and writes
// <out>.json (the figure's data, axes and units) and <out>_*.png pictures, returning the JSON.
// All inputs are validated before any output is written (InputError naming the option).
#pragma once
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/layout.h"
#include "analysis/mtf.h"
#include "analysis/visibility.h"

namespace nlos::analysis {

struct LayoutSpec {
    std::string type = "confocal";           // confocal | laser | exhaustive | capture
    std::vector<double> aperture{1.0, 1.0};  // sensor aperture w, h (metres)
    std::vector<int> grid{32, 32};           // sensor points nx, ny
    std::vector<double> lasers{0.0, 0.0};    // laser: x, y pairs on the wall
    std::vector<double> laser_aperture;      // exhaustive: laser aperture (default: the sensor's)
    std::vector<int> laser_grid{8, 8};       // exhaustive: laser points
    std::string capture;                     // capture: file whose grids give the layout
};
Layout build_layout(const LayoutSpec& s);
nlohmann::json layout_json(const LayoutSpec& s, const Layout& l);

struct ConeReportOptions {
    LayoutSpec layout;
    std::vector<double> point{0, 0, 1};
    int azimuths = 72;
    bool numerical = true;
    MtfOptions mtf;
    std::string out = "cone";
};
nlohmann::json run_cone_report(const ConeReportOptions& o);

struct VisibilityReportOptions {
    LayoutSpec layout;
    Feature feature;
    std::vector<double> psi;  // empty: 0, 5, ..., 60
    SpectralOptions spectral;
    std::string method;  // non-empty: also the reconstruction experiment (synthetic point clouds)
    ReconVisibilityOptions recon;
    std::vector<std::string> volumes;  // non-empty: reconstructions (one per psi) scored the same way
    std::vector<double> spectra_psi;   // angles whose k_y = 0 spectrum slice goes into the JSON
    std::string out = "visibility";
};
nlohmann::json run_visibility_report(const VisibilityReportOptions& o);

struct WallsReportOptions {
    std::vector<double> theta_deg{30, 60, 100, 120, 150};
    double x0_max = 1.0;
    int sensors = 21;
    int bins = 400;
    double delta_t = 0.01;
    double length = 4.0, ds = 0.0005;
    bool falloff = true;
    std::string out = "walls";
};
nlohmann::json run_walls_report(const WallsReportOptions& o);

struct PsfReportOptions {
    double lambda = 0.04;
    std::vector<double> aperture{1.0, 1.0};  // half-widths
    double spacing = 0.01;
    std::vector<double> depths{0.5, 1.0, 2.0};
    std::vector<double> offsets{0.0, 0.5};
    std::string illumination = "oneway";  // oneway | confocal
    double gamma = 0.02;                  // confocal pulse FWHM (metres of path)
    int image_n = 32;
    double image_step = 0.005;
    int map_depths = 16, map_offsets = 16;  // Fresnel error map resolution
    std::string out = "psf";
};
nlohmann::json run_psf_report(const PsfReportOptions& o);

struct WdfReportOptions {
    double lambda = 0.01;
    int n = 256;
    double dx = 0.0025;
    std::vector<double> z{0.15, 0.5, 1.0};
    double sigma = 0.01;          // Gaussian source width (metres)
    double half_aperture = 0.25;  // confocal illumination aperture
    double x_i = 0;               // point illumination position
    std::string out = "wdf";
};
nlohmann::json run_wdf_report(const WdfReportOptions& o);

struct MetricsReportOptions {
    std::string volume;        // volume.h5
    std::string ground_truth;  // capture.h5 whose scene_info holds ground_truth (or a .json with it)
    double depth_threshold = 0.2;
    std::vector<double> bar_widths;  // bar chart groups (bars_scene layout), empty: no line width
    int bars = 3;
    double bar_length = 0.3, bar_gap = 0.06;
    std::vector<double> bar_center{0, 0};
    std::string out = "metrics";
};
nlohmann::json run_metrics_report(const MetricsReportOptions& o);

}  // namespace nlos::analysis
