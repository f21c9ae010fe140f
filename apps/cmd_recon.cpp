// nlos recon capture.h5 --method NAME [params] -o vol.h5 [--png prefix]: any capture the project
// reads to a volume file (and its views), through the method registry (recon/method.h), so every
// registered method is available here. The options are generated from recon::recon_options() and
// the run is a recon::ReconJob (recon/recon_job.h): this file only maps the declarations to CLI11.
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>

#include "apps/command.h"
#include "core/fft.h"
#include "core/progress.h"
#include "core/threads.h"
#include "recon/method.h"
#include "recon/recon_job.h"

namespace {

using nlos::recon::OptionPlace;
using nlos::recon::OptionType;
using nlos::recon::ReconJob;
using nlos::recon::ReconOption;

std::string method_list() {
    std::string s;
    for (auto& m : nlos::recon::methods()) s += "\n  " + m.name + ": " + m.description;
    return s;
}

// A positive number or "auto" (NaN), checked as CLI11 parses it.
CLI::Option* add_positive_or_auto(CLI::App& app, const ReconOption& o, double& target) {
    const std::string flag = o.flag();
    return app.add_option_function<std::string>(
        o.flags,
        [&target, flag](const std::string& v) {
            if (v == "auto") {
                target = std::nan("");
                return;
            }
            char* end = nullptr;
            const double x = std::strtod(v.c_str(), &end);
            if (v.empty() || *end != '\0' || !(x > 0) || !std::isfinite(x))
                throw CLI::ValidationError(flag, "must be a positive number or auto, got '" + v + "'");
            target = x;
        },
        o.help);
}

// One declaration as a CLI11 option bound to its field of `job`.
void add_option(CLI::App& app, const ReconOption& o, ReconJob& job) {
    CLI::Option* opt = std::visit(
        [&](auto get) -> CLI::Option* {
            auto& field = get(job);
            using V = std::decay_t<decltype(field)>;
            if constexpr (std::is_same_v<V, bool>) {
                if (o.type == OptionType::Flag) return app.add_flag(o.flags, field, o.help);
            }
            if constexpr (std::is_same_v<V, double>) {
                if (o.type == OptionType::PositiveOrAuto) return add_positive_or_auto(app, o, field);
            }
            return app.add_option(o.flags, field, o.help);
        },
        o.field);
    if (o.place != OptionPlace::Optional) opt->required();
    if (o.type == OptionType::Count && o.min == 1) opt->check(CLI::PositiveNumber);
}

int run_recon(ReconJob& job) {
    nlos::Timer timer;
    const nlos::recon::MethodInfo& m = job.check();
    const nlos::ThreadLimit limit(job.p.threads);
    const nlos::FftPolicy& fft = nlos::fft_policy();  // a bad NLOS_FFT_PLANNER fails here, before reading
    const nlos::Capture c = job.read(m);
    nlos::Volume v = job.run(m, c, fft);
    job.note_fft_planning(fft, v);
    job.write_volume_file(v);
    job.write_views(v);
    std::fputs(job.summary(v, timer.seconds()).c_str(), stdout);
    return 0;
}

std::function<int()> setup(CLI::App& app) {
    auto job = std::make_shared<ReconJob>();
    app.footer("Methods:" + method_list() +
               "\n\nEnvironment:\n  NLOS_FFT_PLANNER: measure (default) | patient | estimate; measured FFT plans "
               "are kept as FFTW wisdom, so each shape is measured once per machine\n  NLOS_FFTW_WISDOM: the "
               "wisdom file (default ~/.cache/nlos/fftw3f-<host>.wisdom), or none");
    for (const ReconOption& o : nlos::recon::recon_options()) add_option(app, o, *job);
    return [job] { return run_recon(*job); };
}

}  // namespace

nlos::app::Command nlos::app::recon_command() {
    return {"recon", "Reconstruct a volume from a capture (phasor-field RSD cameras and the baselines)", setup};
}
