// nlos convert in -o out.h5: any capture the project reads (tal, Zaragoza HDF5, LCT / f-k .mat)
// to tal's HDF5 schema, optionally binned in time.
#include <memory>

#include "apps/command.h"
#include "core/capture_io.h"

namespace {

struct ConvertArgs {
    std::string input, output;
    nlos::MatReadOptions mat;
};

std::function<int()> setup(CLI::App& app) {
    auto a = std::make_shared<ConvertArgs>();
    app.add_option("input", a->input, "Input capture")->required();
    app.add_option("-o,--output", a->output, "Output tal HDF5 file")->required();
    app.add_option("--bin-width-ps", a->mat.bin_width_ps,
                   "Bin width of .mat captures in ps (default: 4 for LCT rect_data, 32 for f-k meas)");
    app.add_option("--half-width", a->mat.half_width,
                   "Half side of a .mat capture's scanned square, m (default: file's `width`, f-k: 1)");
    app.add_option("--downsample-t", a->mat.downsample_t, "Sum this many bins of a .mat capture into one")
        ->default_val(1)
        ->check(CLI::PositiveNumber);
    app.add_option("--max-bins", a->mat.max_bins, "Keep at most this many bins of a .mat capture (0: all)")
        ->default_val(0);
    return std::function<int()>([a]() {
        nlos::Capture c = nlos::read_capture(a->input, a->mat);
        c.scene_info["converted_from"] = a->input;
        nlos::write_capture(a->output, c);
        return 0;
    });
}

}  // namespace

nlos::app::Command nlos::app::convert_command() {
    return {"convert", "Convert a capture (Zaragoza HDF5, LCT/f-k .mat, tal) to tal's HDF5", setup};
}
