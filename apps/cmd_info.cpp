// nlos info capture.h5: shapes, grids, time window and totals of any capture the project reads.
#include <cmath>
#include <cstdio>
#include <limits>

#include "apps/command.h"
#include "core/capture_io.h"
#include "core/units.h"

namespace {

void print_grid(const char* name, const nlos::WallGrid& g) {
    nlos::Vec3 lo(1e30, 1e30, 1e30), hi(-1e30, -1e30, -1e30);
    for (auto& p : g.xyz)
        for (int k = 0; k < 3; ++k) {
            lo[k] = std::min(lo[k], p[k]);
            hi[k] = std::max(hi[k], p[k]);
        }
    std::printf("%s grid: %s", name, g.format == nlos::GridFormat::X_Y_3 ? "X_Y_3" : "N_3");
    for (auto d : g.dims) std::printf(" %zu", d);
    std::printf(" points, x [%.4g, %.4g] y [%.4g, %.4g] z [%.4g, %.4g] m\n", lo.x, hi.x, lo.y, hi.y, lo.z, hi.z);
}

std::function<int()> setup(CLI::App& app) {
    auto path = std::make_shared<std::string>();
    app.add_option("capture", *path, "Capture file (tal HDF5, Zaragoza HDF5, LCT/f-k .mat)")->required();
    return std::function<int()>([path]() {
        nlos::Capture c = nlos::read_capture(*path);
        std::printf("file: %s\n", path->c_str());
        std::printf("H_format: %s, H shape:", nlos::to_string(c.h_format));
        for (auto d : c.shape) std::printf(" %zu", d);
        std::printf("\nconfocal: %s\n", c.is_confocal() ? "yes" : "no");
        print_grid("sensor", c.sensor_grid);
        print_grid("laser", c.laser_grid);
        double t_end = c.t_start + c.delta_t * c.nt();
        std::printf("time: %zu bins of %.6g m (%.4g ps), window [%.6g, %.6g] m of path\n", c.nt(), c.delta_t,
                    nlos::m_to_ps(c.delta_t), c.t_start, t_end);
        std::printf("t_accounts_first_and_last_bounces: %s\n", c.t_accounts_first_and_last_bounces ? "true" : "false");
        if (nlos::is_fourier(c.h_format)) {
            std::printf("frequencies: %zu, [%.6g, %.6g] cycles/m\n", c.frequencies.size(), c.frequencies.front(),
                        c.frequencies.back());
        } else {
            double sum = 0, mx = 0;
            std::size_t peak_t = 0;
            std::vector<double> per_t(c.nt(), 0.0);
            std::size_t s = c.spatial_size();
            for (std::size_t t = 0; t < c.nt(); ++t)
                for (std::size_t i = 0; i < s; ++i) per_t[t] += c.H[t * s + i];
            for (std::size_t t = 0; t < c.nt(); ++t) {
                sum += per_t[t];
                if (per_t[t] > mx) {
                    mx = per_t[t];
                    peak_t = t;
                }
            }
            std::printf("total: %.6g, mean per point: %.6g, peak bin %zu (t = %.6g m)\n", sum, sum / s, peak_t,
                        c.t_start + (peak_t + 0.5) * c.delta_t);
        }
        if (c.scene_info.contains("original_format"))
            std::printf("original format: %s\n", c.scene_info["original_format"].get<std::string>().c_str());
        return 0;
    });
}

}  // namespace

nlos::app::Command nlos::app::info_command() {
    return {"info", "Print the shape, grids, time window and totals of a capture", setup};
}
