// The reconstruction job and its parameter declarations (recon/recon_job.h), and the one
// wavelength resolver (recon/wavelength.h). The front ends' parity (same set, same defaults) is
// python/tests/test_recon_options.py; their outputs, test_cli_recon and test_cli_parity.py.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "core/error.h"
#include "recon/recon_job.h"
#include "recon/wavelength.h"

using namespace nlos;
using namespace nlos::recon;

namespace {

// The InputError's field and message of f(), or "" when it does not throw one.
template <class F>
std::string input_error(F f) {
    try {
        f();
    } catch (const InputError& e) { return std::string(e.what()); }
    return "";
}

}  // namespace

TEST_CASE("every declaration has its own flag, keyword and field", "[job]") {
    std::set<std::string> flags, keywords;
    const ReconJob defaults;
    for (const ReconOption& o : recon_options()) {
        CHECK(flags.insert(o.flag()).second);
        CHECK(keywords.insert(o.keyword()).second);
        CHECK(o.keyword().find('-') == std::string::npos);
        CHECK(!o.help.empty());
        // Setting this field changes this option's value and no other.
        ReconJob j;
        std::visit(
            [&](auto get) {
                auto& f = get(j);
                using V = std::decay_t<decltype(f)>;
                if constexpr (std::is_same_v<V, std::string>)
                    f += "x";
                else if constexpr (std::is_same_v<V, bool>)
                    f = !f;
                else if constexpr (std::is_same_v<V, double>)
                    f = std::isnan(f) ? 0.5 : f + 1.5;
                else
                    f = f + 3;
            },
            o.field);
        for (const ReconOption& q : recon_options())
            CHECK((option_value_text(q, j) != option_value_text(q, defaults)) == (&q == &o));
    }
    CHECK(flags.count("--output"));
    CHECK(keywords.count("output"));
}

TEST_CASE("the job's checks run in the CLI's order and convert --max-memory once", "[job]") {
    ReconJob j;
    j.p.method = "no-such-method";
    j.p.threads = -1;
    CHECK(input_error([&] { j.check(); }).rfind("--method: unknown method 'no-such-method'", 0) == 0);
    j.p.method = "lct";
    CHECK(input_error([&] { j.check(); }) == "--threads: must be >= 0");
    j.p.threads = 0;
    j.max_memory_gib = -1;
    CHECK(input_error([&] { j.check(); }) == "--max-memory: must be >= 0");
    j.max_memory_gib = 1.5;
    j.input = "in.h5";
    CHECK(&j.check() == &find_method("lct"));
    CHECK(j.p.max_memory_bytes == 1.5 * 1024 * 1024 * 1024);
    CHECK(j.p.input_path == "in.h5");
}

TEST_CASE("the output files checked are the volume and each prefix's first view", "[job]") {
    ReconJob j;
    CHECK(j.output_files().empty());
    j.output = "v.h5";
    j.png = "p";
    j.exr = "e";
    CHECK(j.output_files() == std::vector<std::string>{"v.h5", "p_front.png", "e_front.exr"});
}

TEST_CASE("one wavelength resolver: the method's default for auto, the same checks otherwise", "[wavelength]") {
    const WavelengthRule rule{"test wavelength", "it would alias", 0, 0.1};
    int calls = 0;
    auto automatic = [&] {
        ++calls;
        return 0.42;
    };
    CHECK(resolve_wavelength(std::nan(""), 0.05, false, rule, automatic) == 0.42);
    CHECK(calls == 1);
    CHECK(resolve_wavelength(0.2, 0.05, false, rule, automatic) == 0.2);
    CHECK(calls == 1);
    CHECK(input_error([&] { resolve_wavelength(-1, 0.05, false, rule, automatic); }) ==
          "--wavelength: must be a positive number of metres");
    CHECK(input_error([&] {
              resolve_wavelength(0.09, 0.05, false, rule, automatic);
          }).find("test wavelength 0.090000 m is below twice the wall spacing (0.100000 m): it would alias") !=
          std::string::npos);
    // allow_aliasing lets an undersampled one through, not one below the rule's least path.
    CHECK(resolve_wavelength(0.2, 0.2, true, rule, automatic) == 0.2);
    CHECK(input_error([&] {
              resolve_wavelength(0.05, 0.01, true, rule, automatic);
          }).find("below two time bins (0.100000 m)") != std::string::npos);
    const WavelengthRule loose{"w", "x", 1e-9, 0};
    CHECK(!below_sampling_limit(0.1 * (1 - 1e-12), 0.05, loose));
    CHECK(below_sampling_limit(0.1 * (1 - 1e-12), 0.05, rule));
}
