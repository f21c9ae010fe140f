// The analyses of `nlos analyze` (apps/cmd_analyze.cpp) and nlos.analyze (python/src/bind_analyze.cpp,
// python/nlos/analyze.py) as one table: each analysis with its parameters, one declaration each
// (flag, unit, type, the field of AnalyzeArgs it fills, help text), the function that runs its
// report and the summary the CLI prints. The front ends only turn the declarations into CLI11
// options and Python keywords; python/tests/test_analyze_options.py checks that both take the same
// set with the same defaults.
#pragma once
#include <cstddef>
#include <functional>
#include <string>
#include <variant>
#include <vector>

#include <nlohmann/json.hpp>

#include "analysis/report.h"
#include "core/registry.h"

namespace nlos::analysis {

// `nlos analyze cone`: the report's options and the model by name.
struct ConeArgs {
    ConeReportOptions o;
    std::string model = to_string(MtfOptions{}.model);
};

// `nlos analyze visibility`: the report's options and those read as names and lists before they
// become its Feature, SpectralOptions and ReconVisibilityOptions (defaults: theirs).
struct VisibilityArgs {
    VisibilityReportOptions o;
    std::string feature;
    std::vector<double> point, normal, band, recon_band;
    VisibilityArgs();
};

// Every analysis's parameters, as both front ends fill them (the defaults are the report options').
struct AnalyzeArgs {
    ConeArgs cone;
    VisibilityArgs visibility;
    WallsReportOptions walls;
    PsfReportOptions psf;
    WdfReportOptions wdf;
    MetricsReportOptions metrics;
};

// What an option holds and how each front end reads it.
enum class AnalyzeType {
    Text,         // a word (CLI: text; Python: str)
    Path,         // a file the analysis reads (CLI: text; Python: str or os.PathLike)
    Prefix,       // the output prefix (as Path; the report writes <prefix>.json and <prefix>_*.png)
    Paths,        // files the analysis reads, comma-separated (Python: a sequence or one)
    Flag,         // present or not (Python: True / False)
    NegatedFlag,  // as Flag, the field holding its negation ("--no-falloff" clears `falloff`)
    Integer,      // an int, checked by the report
    Count,        // a non-negative count (size_t)
    Number,       // a double, checked by the report
    Numbers,      // doubles, comma-separated (Python: a sequence or one number)
    Integers,     // ints, comma-separated (Python: a sequence or one integer)
};

// Where the option's value lives in AnalyzeArgs (one accessor of the field's type).
template <class T>
using ArgsField = std::function<T&(AnalyzeArgs&)>;
using ArgsFieldRef =
    std::variant<ArgsField<std::string>, ArgsField<bool>, ArgsField<int>, ArgsField<std::size_t>, ArgsField<double>,
                 ArgsField<std::vector<double>>, ArgsField<std::vector<int>>, ArgsField<std::vector<std::string>>>;

struct AnalyzeOption {
    std::string flag;  // the CLI's spelling: "--point", "--analytic-only"
    std::string unit;  // "m", "deg", "cycles/m", "" (recorded for tables; the help text says it too)
    AnalyzeType type;
    ArgsFieldRef field;
    std::string help;                  // the help text of `nlos analyze <name> --help`
    std::size_t count = 0;             // Numbers / Integers: exactly this many values (0: any)
    bool show_default = true;          // --help quotes the default (CLI11's capture_default_str)
    bool required = false;             // CLI: a required option (Python: a positional argument)
    std::vector<std::string> aliases;  // older flags that still work ("--lambda"), left out of --help

    std::string name() const;     // the flag without dashes: "point", "laser-grid"
    std::string keyword() const;  // the Python keyword: "point", "laser_grid"
    // The Python keywords of the aliases: each alias's name (dashes as underscores), and with a
    // trailing underscore too where that name is a Python keyword ("lambda", "lambda_").
    std::vector<std::string> alias_keywords() const;
};

struct Analysis {
    std::string name, description;
    std::string footer;  // printed after the options by --help ("": none)
    std::vector<AnalyzeOption> options;
    // Runs the report from the arguments (names and lists converted, InputError naming the flag
    // first); returns its JSON, the files written under "files".
    nlohmann::json (*run)(AnalyzeArgs&);
    // What `nlos analyze <name>` prints before the files it wrote ("" for nothing).
    std::string (*summary)(const AnalyzeArgs&, const nlohmann::json&);
};

// Every analysis, in the order of `nlos analyze --help`.
const Registry<Analysis>& analyses();

// The value an option's field holds in `a`, written as --help quotes defaults ("[0,0,1]" for a
// list, "true" / "false" for flags: the flag given or not).
std::string option_value_text(const AnalyzeOption& o, AnalyzeArgs& a);

}  // namespace nlos::analysis
