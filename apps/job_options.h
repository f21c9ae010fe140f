// The CLI11 options of a job's declarations (render/options.h): one option per declaration, bound
// to its field of the job, in the declarations' order (the order of --help).
#pragma once
#include <type_traits>
#include <variant>
#include <vector>

#include <CLI/CLI.hpp>

#include "render/options.h"

namespace nlos::app {

template <class Job>
CLI::Option* add_job_option(CLI::App& app, const render::JobOption<Job>& o, Job& job) {
    CLI::Option* opt = std::visit(
        [&](auto get) -> CLI::Option* {
            auto& field = get(job);
            using V = std::decay_t<decltype(field)>;
            if constexpr (std::is_same_v<V, bool>) {
                return app.add_flag(o.flags, field, o.help);
            } else {
                return app.add_option(o.flags, field, o.help);
            }
        },
        o.field);
    if (o.place == render::OptionPlace::Positional) opt->required();
    if (o.check == render::OptionCheck::NonNegative) opt->check(CLI::NonNegativeNumber);
    return opt;
}

template <class Job>
void add_job_options(CLI::App& app, const std::vector<render::JobOption<Job>>& options, Job& job) {
    for (const render::JobOption<Job>& o : options) add_job_option(app, o, job);
}

}  // namespace nlos::app
