// `nlos render --help` and `nlos dataset --help` list exactly the declarations of
// render::render_options() and dataset::dataset_options() (the options are generated from them,
// apps/job_options.h), in their order, with their help texts; the declarations' defaults are the
// jobs' own. The Python face of the render declarations: python/tests/test_render_options.py.
#include <catch2/catch.hpp>

#include <sstream>
#include <string>

#include "cli_run.h"
#include "dataset/dataset_job.h"
#include "render/render_job.h"

namespace {

std::string dir() {
    static const nlos::test::ScratchDir d("test_cli_options");
    return d.path();
}

std::string words(const std::string& s) {
    std::istringstream in(s);
    std::string w, out;
    while (in >> w) out += (out.empty() ? "" : " ") + w;
    return out;
}

template <class Job>
void check_help(const std::string& command, const std::vector<nlos::render::JobOption<Job>>& options) {
    const nlos::test::CliRun r = nlos::test::run_cli(command + " --help", dir());
    REQUIRE(r.code == 0);
    const std::string text = words(r.out);
    std::size_t at = text.find("Options:"), listed = 0;
    REQUIRE(at != std::string::npos);
    for (const auto& o : options) {
        INFO(command << " " << o.flags);
        if (o.place == nlos::render::OptionPlace::Positional) {
            CHECK(text.find(command + " [OPTIONS] " + o.flags) != std::string::npos);
            continue;
        }
        const std::size_t f = text.find(" " + o.flags + " ", at);
        REQUIRE(f != std::string::npos);
        CHECK(text.find(words(o.help), f) != std::string::npos);
        at = f;
        ++listed;
    }
    // Nothing else: the declared options and CLI11's --help.
    std::size_t options_listed = 0;
    for (std::size_t p = r.out.find("\n  -"); p != std::string::npos; p = r.out.find("\n  -", p + 1)) ++options_listed;
    CHECK(options_listed == listed + 1);
}

}  // namespace

TEST_CASE("nlos render --help lists the render declarations", "[cli]") {
    check_help("render", nlos::render::render_options());
}

TEST_CASE("nlos dataset --help lists the dataset declarations", "[cli]") {
    check_help("dataset", nlos::dataset::dataset_options());
}

TEST_CASE("the declarations' keywords and defaults", "[cli]") {
    using nlos::render::option_value_text;
    const nlos::render::RenderJob job;
    for (const auto& o : nlos::render::render_options())
        if (o.name() == "seed") CHECK(option_value_text(o, job) == "none");
    const nlos::dataset::DatasetJob d;
    for (const auto& o : nlos::dataset::dataset_options()) {
        if (o.name() == "shard") CHECK(option_value_text(o, d) == "0/1");
        if (o.name() == "split-points") CHECK(o.keyword() == "split_points");
        if (o.name() == "threads") CHECK(o.check == nlos::render::OptionCheck::NonNegative);
    }
}
