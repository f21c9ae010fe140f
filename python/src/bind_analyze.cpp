// nlos._analyze: `nlos analyze cone|visibility|walls|psf|wdf|metrics` (apps/cmd_analyze.cpp). The
// analyses, their keywords and their runs come from the library (analysis/analyze_options.h:
// analyses(), one declaration per option): each option is a keyword of its name (dashes as
// underscores; analytic_only / no_falloff for the negated flags; an alias's keywords too, lambda
// and lambda_ for --lambda); the reports do the work, write <out>.json and the PNGs, and return the
// JSON. This file only converts.
#include <type_traits>

#include "analysis/analyze_options.h"
#include "python/src/bindings.h"
#include "python/src/call.h"

namespace nlos::pyglue {

namespace {

using analysis::AnalyzeArgs;
using analysis::AnalyzeOption;
using analysis::AnalyzeType;

const analysis::Analysis& find_analysis(const std::string& what) {
    if (const analysis::Analysis* a = analysis::analyses().find(what)) return *a;
    throw py::value_error("analyze: unknown analysis '" + what + "' (known: " + analysis::analyses().names() + ")");
}

// One keyword (`kw`: the option's own or an alias's) read into its field of `args` (the field's
// value is the default).
void read_keyword(Kwargs& k, py::dict& kwargs, const AnalyzeOption& o, const std::string& kw, AnalyzeArgs& args) {
    std::visit(
        [&](const auto& get) {
            auto& f = get(args);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, std::string>) {
                if (o.type == AnalyzeType::Text) {
                    f = k.string(kw, f);
                } else if (k.has(kw)) {
                    std::string v = fspath(kwargs[py::str(kw)], kw);
                    if (!v.empty() || o.type != AnalyzeType::Prefix) f = v;  // out="": the default prefix
                }
            } else if constexpr (std::is_same_v<V, bool>) {
                const bool negated = o.type == AnalyzeType::NegatedFlag;
                f = k.boolean(kw, f != negated) != negated;
            } else if constexpr (std::is_same_v<V, int>) {
                f = static_cast<int>(k.integer(kw, f));
            } else if constexpr (std::is_same_v<V, std::size_t>) {
                f = static_cast<std::size_t>(k.integer(kw, static_cast<long long>(f), 0));
            } else if constexpr (std::is_same_v<V, double>) {
                f = k.number(kw, f);
            } else if constexpr (std::is_same_v<V, std::vector<double>>) {
                f = k.numbers(kw, f, o.count);
            } else if constexpr (std::is_same_v<V, std::vector<int>>) {
                f = k.integers(kw, f, o.count);
            } else {
                f = k.strings(kw, f);
            }
        },
        o.field);
}

// The files an option names for FileNotFoundError (raise_input_error): those it reads, and the
// prefix's JSON.
void add_paths(const AnalyzeOption& o, AnalyzeArgs& args, std::vector<std::string>& paths) {
    std::visit(
        [&](const auto& get) {
            const auto& f = get(args);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, std::string>) {
                if (o.type == AnalyzeType::Path) paths.push_back(f);
                if (o.type == AnalyzeType::Prefix) paths.push_back(f + ".json");
            } else if constexpr (std::is_same_v<V, std::vector<std::string>>) {
                paths.insert(paths.end(), f.begin(), f.end());
            }
        },
        o.field);
}

// The keywords as the analysis's arguments (TypeError for an unknown keyword); the files they name
// are added to `paths`.
AnalyzeArgs parse_keywords(const analysis::Analysis& a, py::dict kwargs, std::vector<std::string>& paths) {
    Kwargs k(kwargs, "analyze." + a.name + "()");
    AnalyzeArgs args;
    for (const AnalyzeOption& o : a.options) {
        read_keyword(k, kwargs, o, o.keyword(), args);
        for (const std::string& alias : o.alias_keywords()) read_keyword(k, kwargs, o, alias, args);
        add_paths(o, args, paths);
    }
    k.finish();
    return args;
}

nlohmann::json analyze(const std::string& what, py::dict kw, std::vector<std::string>& paths) {
    const analysis::Analysis& a = find_analysis(what);
    AnalyzeArgs args = parse_keywords(a, kw, paths);
    // The analyses read captures and volumes and write some (visibility): all under the HDF5 lock.
    return locked_call([&] { return a.run(args); });
}

// The declarations as Python sees them (for the tests and the docstrings), per analysis: keyword,
// aliases, flag, type, unit, default (as --help quotes it), help, whether --help quotes the default.
py::dict option_table() {
    static const char* const types[] = {"text",    "path",  "prefix", "paths",   "flag",    "negated_flag",
                                        "integer", "count", "number", "numbers", "integers"};
    py::dict out;
    for (const analysis::Analysis& a : analysis::analyses()) {
        AnalyzeArgs defaults;
        py::list opts;
        for (const AnalyzeOption& o : a.options) {
            py::dict d;
            d["keyword"] = o.keyword();
            d["aliases"] = o.alias_keywords();
            d["flag"] = o.flag;
            d["flag_aliases"] = o.aliases;
            d["type"] = types[static_cast<int>(o.type)];
            d["unit"] = o.unit;
            d["count"] = o.count;
            d["default"] = analysis::option_value_text(o, defaults);
            d["show_default"] = o.show_default;
            d["required"] = o.required;
            d["help"] = o.help;
            opts.append(d);
        }
        out[py::str(a.name)] =
            py::dict(py::arg("description") = a.description, py::arg("footer") = a.footer, py::arg("options") = opts);
    }
    return out;
}

// What analyze.<what>() would run with for these keywords: keyword -> the value as --help quotes it.
py::dict parsed_keywords(const std::string& what, py::dict kwargs) {
    const analysis::Analysis& a = find_analysis(what);
    std::vector<std::string> paths;
    AnalyzeArgs args = guarded(paths, [&] { return parse_keywords(a, kwargs, paths); });
    py::dict d;
    for (const AnalyzeOption& o : a.options) d[py::str(o.keyword())] = analysis::option_value_text(o, args);
    return d;
}

}  // namespace

void bind_analyze(py::module_& m) {
    m.def(
        "_analyze",
        [](const std::string& what, py::dict kwargs) {
            std::vector<std::string> paths;
            nlohmann::json j;
            try {
                j = analyze(what, kwargs, paths);
            } catch (const InputError& e) { raise_input_error(e, paths); }
            return to_python(j);
        },
        py::arg("what"), py::arg("kwargs"), "Internal: nlos.analyze.<what>() (see nlos.analyze).");
    m.def("_analyze_options", option_table,
          "Internal: every analysis of nlos.analyze / `nlos analyze` with the declaration of each parameter "
          "(analysis/analyze_options.h).");
    m.def("_analyze_parse", parsed_keywords, py::arg("what"), py::arg("kwargs"),
          "Internal: the parameters analyze.<what>() would run with for these keywords (values as --help quotes "
          "them).");
}

}  // namespace nlos::pyglue
