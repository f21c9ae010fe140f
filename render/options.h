// The shape of a run's parameter declarations, one per parameter, for the jobs of render/ and
// dataset/ (render::RenderJob, dataset::DatasetJob): the CLI's options (apps/job_options.h) and,
// where a Python face exists, its keywords (python/src/bind_render.cpp) are generated from them,
// so neither front end spells an option by hand.
#pragma once
#include <algorithm>
#include <cstddef>
#include <string>
#include <type_traits>
#include <variant>
#include <vector>

namespace nlos::render {

// What an option holds and how each front end reads it.
enum class OptionType {
    Path,     // a file or folder (CLI: text; Python: str or os.PathLike, None: unset)
    Text,     // a word (CLI: text; Python: str)
    Integer,  // an int (CLI: checked by `check`; Python: an integer, checked by the job)
    Count,    // a non-negative count (size_t)
    Items,    // a list of item indices (CLI: repeatable)
    Seed,     // a non-negative seed, or unset (-1: the config's own; Python: None)
    Flag,     // present or not (CLI: a flag; Python: True / False)
};

// What the CLI checks as it parses the value (the job checks it again for the other front ends).
enum class OptionCheck { None, NonNegative };

enum class OptionPlace {
    Positional,  // CLI: a required positional argument; Python: the function's first argument
    Optional,
};

// Where the option's value lives in a job (one accessor of the field's type).
template <class Job, class T>
using JobField = T& (*)(Job&);
template <class Job>
using JobFieldRef =
    std::variant<JobField<Job, std::string>, JobField<Job, bool>, JobField<Job, int>, JobField<Job, long long>,
                 JobField<Job, std::size_t>, JobField<Job, std::vector<std::size_t>>>;

template <class Job>
struct JobOption {
    std::string flags;  // the CLI's spelling, as CLI11 takes it: "config", "--seed", "-o,--output"
    std::string unit;   // "" for all of today's options (kept for tables, as ReconOption's)
    OptionType type;
    JobFieldRef<Job> field;
    std::string help;  // the help text of `--help`
    OptionPlace place = OptionPlace::Optional;
    OptionCheck check = OptionCheck::None;
    std::string doc;                 // the Python docstring's paragraph ("": no Python keyword)
    bool python_positional = false;  // Python: also taken by position (after the Python-only ones)

    // The long flag: "--output", "--seed" (a positional's name as it is).
    std::string flag() const {
        const std::size_t comma = flags.rfind(',');
        return comma == std::string::npos ? flags : flags.substr(comma + 1);
    }
    // The long flag without dashes: "output", "split-points".
    std::string name() const {
        const std::string f = flag();
        return f.substr(f.find_first_not_of('-'));
    }
    // The Python keyword: "output", "split_points".
    std::string keyword() const {
        std::string k = name();
        std::replace(k.begin(), k.end(), '-', '_');
        return k;
    }
};

// The value an option's field holds in `job`, as the tests compare defaults: the number, the
// text, "true" / "false" for flags, "none" for an unset seed, items joined by commas.
template <class Job>
std::string option_value_text(const JobOption<Job>& o, Job job) {
    return std::visit(
        [&](auto get) -> std::string {
            const auto& f = get(job);
            using V = std::decay_t<decltype(f)>;
            if constexpr (std::is_same_v<V, std::string>) {
                return f;
            } else if constexpr (std::is_same_v<V, bool>) {
                return f ? "true" : "false";
            } else if constexpr (std::is_same_v<V, std::vector<std::size_t>>) {
                std::string s;
                for (std::size_t i : f) s += (s.empty() ? "" : ",") + std::to_string(i);
                return s;
            } else {
                if (o.type == OptionType::Seed && f < 0) return "none";
                return std::to_string(f);
            }
        },
        o.field);
}

}  // namespace nlos::render
