// nlos analyze cone|visibility|walls|psf|wdf|metrics: the missing-cone and resolution analyses.
// Each subcommand writes <out>.json and <out>_*.png; bad input exits with code 2. The subcommands,
// their options and their runs come from the library (analysis/analyze_options.h: analyses());
// this file only maps the declarations to CLI11.
#include <cstdio>
#include <memory>
#include <set>
#include <type_traits>

#include "analysis/analyze_options.h"
#include "apps/command.h"

namespace {

using nlos::analysis::AnalyzeArgs;
using nlos::analysis::AnalyzeOption;
using nlos::analysis::AnalyzeType;

// One flag of a declaration (its own or an alias) as a CLI11 option bound to its field of `args`.
CLI::Option* add_flag_option(CLI::App* s, const AnalyzeOption& o, const std::string& flag, const std::string& help,
                             AnalyzeArgs& args) {
    return std::visit(
        [&](const auto& get) -> CLI::Option* {
            auto& f = get(args);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, bool>) {
                return s->add_flag((o.type == AnalyzeType::NegatedFlag ? "!" : "") + flag, f, help);
            } else {
                CLI::Option* opt = s->add_option(flag, f, help);
                if constexpr (!std::is_arithmetic_v<V> && !std::is_same_v<V, std::string>) opt->delimiter(',');
                if (o.count > 0) opt->expected(static_cast<int>(o.count));
                if (o.show_default) opt->capture_default_str();
                return opt;
            }
        },
        o.field);
}

// CLI11's help, without the aliases: options of their own (so that their errors name them), left
// out of --help, which names each parameter once.
class HelpWithoutAliases : public CLI::Formatter {
public:
    std::set<const CLI::Option*> aliases;
    std::string make_option(const CLI::Option* opt, bool is_positional) const override {
        return aliases.count(opt) ? "" : CLI::Formatter::make_option(opt, is_positional);
    }
};

// One declaration: its option, and each alias as an option on the same field, left out of --help.
void add_option(CLI::App* s, const AnalyzeOption& o, AnalyzeArgs& args, HelpWithoutAliases& help) {
    CLI::Option* opt = add_flag_option(s, o, o.flag, o.help, args);
    if (o.required) opt->required();
    for (const std::string& alias : o.aliases) help.aliases.insert(add_flag_option(s, o, alias, o.help, args));
}

std::function<int()> setup(CLI::App& app) {
    app.require_subcommand(1);
    auto args = std::make_shared<AnalyzeArgs>();
    auto help = std::make_shared<HelpWithoutAliases>();
    std::vector<std::pair<CLI::App*, const nlos::analysis::Analysis*>> subs;
    for (const nlos::analysis::Analysis& a : nlos::analysis::analyses()) {
        CLI::App* s = app.add_subcommand(a.name, a.description);
        s->formatter(help);
        if (!a.footer.empty()) s->footer(a.footer);
        for (const AnalyzeOption& o : a.options) add_option(s, o, *args, *help);
        subs.emplace_back(s, &a);
    }
    return [args, subs] {
        for (const auto& [s, a] : subs) {
            if (!s->parsed()) continue;
            const nlohmann::json j = a->run(*args);
            std::fputs(a->summary(*args, j).c_str(), stdout);
            for (auto& f : j["files"]) std::printf("wrote %s\n", f.get<std::string>().c_str());
        }
        return 0;
    };
}

}  // namespace

nlos::app::Command nlos::app::analyze_command() {
    return {"analyze", "Missing-cone analysis: Fourier cones, feature visibility, invisible walls, PSFs, WDFs, metrics",
            setup};
}
