// Reconstruct one capture with several methods in one process and score each against the
// renderer's ground truth (analysis/metrics.h, as `nlos analyze metrics`): the chart scripts'
// inner loop without a process start and a volume file per run. Prints one CSV row per method as
// soon as it finishes (flushed, so a driver can enforce a time budget per method):
//   label,status,seconds,runs,peak_rss_bytes,depth_rmse_m,depth_mae_m,coverage,psnr_db,ssim,shape_iou,ncc,message
// (ncc: the front view's zero-mean normalised cross-correlation with the ground truth's albedo on
// the volume's x, y, analysis/metrics.h VolumeScore::ncc)
// seconds: median over --repeats runs of the method alone (Params -> Volume), less the time FFTW's
// planner took in that run (measuring a shape new to the machine is a one-time cost, core/fft.h;
// from wisdom it is milliseconds); peak_rss_bytes: the
// process's peak resident memory during the method's runs (the peak is reset before each method
// through /proc/self/clear_refs, so it includes the capture, as `nlos recon`'s does).
// A method that throws gives status "failed" and the message; NaN scores give "diverged".
// Method specs: LABEL=METHOD[,key=value...], keys: wavelength allow_aliasing cycles spectrum_threshold filter
// log_sigma snr midpoint sections frequency_block perspective_alpha compensate_falloff x_min x_max
// y_min y_max z_min z_max voxel voxel_z background, e.g. fbp-log=fbp,filter=log  rsd-mid=lct,midpoint=1
// --save PREFIX also writes each volume to PREFIX_LABEL.h5 (for `nlos analyze visibility --volumes`).
// --repeat-budget S: after the first run, repeat only while the method's runs so far took less
// than S seconds in total (slow methods then report fewer runs; `runs` says how many).
// Usage: bench_sweep CAPTURE SPEC... [--repeats 3] [--repeat-budget 0] [--threads 2] [--threshold 0.2]
//        [--save PREFIX]
#include <CLI/CLI.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <memory>
#include <sstream>

#include "analysis/metrics.h"
#include "benchmarks/bench_main.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/fft.h"
#include "core/memory.h"
#include "core/progress.h"
#include "core/threads.h"
#include "core/volume.h"
#include "recon/method.h"

using namespace nlos;

namespace {

struct Spec {
    std::string label;
    recon::Params p;
};

double number(const std::string& key, const std::string& v) {
    try {
        std::size_t used = 0;
        double x = std::stod(v, &used);
        if (used != v.size()) throw std::invalid_argument(v);
        return x;
    } catch (const std::exception&) { throw InputError("spec key " + key, "not a number: \"" + v + "\""); }
}

Spec parse_spec(const std::string& s) {
    Spec out;
    auto eq = s.find('=');
    if (eq == std::string::npos || eq == 0)
        throw InputError("spec \"" + s + "\"", "expected LABEL=METHOD[,key=value...]");
    out.label = s.substr(0, eq);
    std::stringstream rest(s.substr(eq + 1));
    std::string item;
    bool first = true;
    recon::Params& p = out.p;
    recon::VolumeSpec& v = p.volume;
    while (std::getline(rest, item, ',')) {
        if (first) {
            p.method = item;
            first = false;
            continue;
        }
        auto e = item.find('=');
        if (e == std::string::npos) throw InputError("spec \"" + s + "\"", "expected key=value, got \"" + item + "\"");
        std::string k = item.substr(0, e), val = item.substr(e + 1);
        if (k == "wavelength")
            p.wavelength = number(k, val);
        else if (k == "cycles")
            p.cycles = number(k, val);
        else if (k == "allow_aliasing")
            p.allow_aliasing = number(k, val) != 0;
        else if (k == "spectrum_threshold")
            p.spectrum_threshold = number(k, val);
        else if (k == "filter")
            p.filter = val;
        else if (k == "background")
            p.background = val;
        else if (k == "log_sigma")
            p.log_sigma = number(k, val);
        else if (k == "snr")
            p.snr = number(k, val);
        else if (k == "midpoint")
            p.midpoint = number(k, val) != 0;
        else if (k == "compensate_falloff")
            p.compensate_falloff = number(k, val) != 0;
        else if (k == "sections")
            p.sections = static_cast<int>(number(k, val));
        else if (k == "frequency_block")
            p.frequency_block = static_cast<int>(number(k, val));
        else if (k == "perspective_alpha")
            p.perspective_alpha = number(k, val);
        else if (k == "x_min")
            v.x_min = number(k, val);
        else if (k == "x_max")
            v.x_max = number(k, val);
        else if (k == "y_min")
            v.y_min = number(k, val);
        else if (k == "y_max")
            v.y_max = number(k, val);
        else if (k == "z_min")
            v.z_min = number(k, val);
        else if (k == "z_max")
            v.z_max = number(k, val);
        else if (k == "voxel")
            v.voxel = number(k, val);
        else if (k == "voxel_z")
            v.voxel_z = number(k, val);
        else
            throw InputError("spec \"" + s + "\"", "unknown key \"" + k + "\"");
    }
    if (p.method.empty()) throw InputError("spec \"" + s + "\"", "no method");
    recon::find_method(p.method);  // InputError listing the known names
    return out;
}

// Resets the kernel's peak-RSS counter of this process (Linux >= 4.0); false if not possible.
bool reset_peak_rss() {
    std::ofstream f("/proc/self/clear_refs");
    if (!f) return false;
    f << "5";
    return static_cast<bool>(f);
}

std::string csv_text(std::string s) {
    std::replace(s.begin(), s.end(), ',', ';');
    std::replace(s.begin(), s.end(), '\n', ' ');
    return s;
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App app{"Reconstruct one capture with several methods and score each against the ground truth"};
    std::string capture_path, save;
    std::vector<std::string> specs;
    int repeats = 1, threads = 2;
    double threshold = 0.2, repeat_budget = 0;
    app.add_option("capture", capture_path, "Rendered capture with ground truth (tal HDF5)")->required();
    app.add_option("specs", specs, "LABEL=METHOD[,key=value...]")->required();
    app.add_option("--repeats", repeats, "Timed runs per method (median reported)")->check(CLI::PositiveNumber);
    app.add_option("--threads", threads, "Threads (0: all)");
    app.add_option("--threshold", threshold, "Depth mask: fraction of the global maximum");
    app.add_option("--repeat-budget", repeat_budget, "Repeat only while the runs so far took less (s; 0: always)");
    app.add_option("--save", save, "Also write each volume to PREFIX_LABEL.h5");
    CLI11_PARSE(app, argc, argv);
    return bench_main("error", [&] {
        std::vector<Spec> parsed;
        for (auto& s : specs) parsed.push_back(parse_spec(s));
        const ThreadLimit limit(threads);
        Capture c = read_capture(capture_path);
        analysis::GroundTruthMaps gt = analysis::parse_ground_truth(c.scene_info, capture_path);
        for (auto& s : parsed) {
            s.p.threads = threads;
            s.p.quiet = true;
            s.p.input_path = capture_path;
            bool peak_ok = reset_peak_rss();
            std::vector<double> times;
            std::string status = "ok", message;
            analysis::VolumeScore sc;
            try {
                const auto& m = recon::find_method(s.p.method);
                Volume v;
                double spent = 0;
                for (int r = 0; r < repeats; ++r) {
                    if (r > 0 && repeat_budget > 0 && spent >= repeat_budget) break;
                    v = Volume();
                    Timer t;
                    const double plan0 = fft_planning_seconds();
                    v = m.run(c, s.p);
                    times.push_back(t.seconds() - (fft_planning_seconds() - plan0));
                    spent += times.back();
                }
                if (!save.empty()) write_volume(save + "_" + s.label + ".h5", v);
                sc = analysis::score_volume(v, gt, threshold);
                if (!std::isfinite(sc.depth.rmse) || !std::isfinite(sc.ssim)) {
                    status = "diverged";
                    message = "scores are NaN";
                }
            } catch (const std::exception& e) {
                status = "failed";
                message = e.what();
            }
            double med = std::nan("");
            if (!times.empty()) {
                std::sort(times.begin(), times.end());
                std::size_t n = times.size();
                med = n % 2 ? times[n / 2] : 0.5 * (times[n / 2 - 1] + times[n / 2]);
            }
            double peak = peak_ok ? peak_memory_bytes() : std::nan("");
            if (status == "failed") {
                std::printf("%s,failed,%.6g,%zu,%.0f,,,,,,,,%s\n", csv_text(s.label).c_str(), med, times.size(), peak,
                            csv_text(message).c_str());
            } else {
                std::printf("%s,%s,%.6g,%zu,%.0f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g,%s\n", csv_text(s.label).c_str(),
                            status.c_str(), med, times.size(), peak, sc.depth.rmse, sc.depth.mae, sc.depth.coverage,
                            sc.psnr, sc.ssim, sc.iou, sc.ncc, csv_text(message).c_str());
            }
            std::fflush(stdout);
        }
        return 0;
    });
}
