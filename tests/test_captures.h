// Small inputs for the tests: synthetic captures (recon/synthetic.h; test_recon_* and test_cli_*
// link recon) and a tiny dataset config.
#pragma once
#include <nlohmann/json.hpp>

#include <cstddef>
#include <string>

#include "recon/synthetic.h"

namespace nlos::test {

// Options for `bins` time bins of `delta_t` metres of path each and a Gaussian pulse of FWHM
// `pulse_fwhm` metres (0: the linear splat between the two nearest bins); the rest as SynthOptions.
inline recon::SynthOptions synth_options(std::size_t bins, double delta_t, double pulse_fwhm = 0.0) {
    recon::SynthOptions o;
    o.bins = bins;
    o.delta_t = delta_t;
    o.pulse_fwhm = pulse_fwhm;
    return o;
}

// A dataset config of `items` tiny items (seed 11, output_dir "out") of two families, letters and
// patches, with drawn poses and sample counts: 8 x 8 confocal scans of 64 bins of 128 ps.
inline nlohmann::json tiny_dataset_config(const std::string& name, int items) {
    nlohmann::json j = nlohmann::json::parse(R"({
      "seed": 11, "output_dir": "out",
      "families": [
        {"family": "letters", "strings": ["4", "L"], "height": 0.3, "stroke_width": 0.05,
         "depth": [0.6, 0.9], "x": [-0.1, 0.1], "yaw_deg": [-20, 20], "albedo": [0.5, 0.9]},
        {"family": "patches", "count": [1, 2], "width": [0.1, 0.3], "height": [0.1, 0.3],
         "depth": [0.5, 1.0], "pitch_deg": [-30, 30], "metallic": {"choice": [0, 0.5]}, "roughness": [0.3, 1]}
      ],
      "capture": {
        "relay_wall": {"size": [1, 1]},
        "scan": {"type": "confocal", "sensor_grid": [8, 8]},
        "time": {"bins": 64, "bin_width_ps": 128, "start_ps": 0},
        "render": {"samples_per_point": {"choice": [32, 64]}, "ground_truth_resolution": 16}
      }
    })");
    j["name"] = name;
    j["items"] = items;
    return j;
}

}  // namespace nlos::test
