// Keyed draws, parameter parsing and the capture template of dataset configs.
#include <catch2/catch.hpp>

#include <cmath>
#include <set>

#include "core/config.h"
#include "core/error.h"
#include "dataset/params.h"

using namespace nlos;
using namespace nlos::dataset;

namespace {
Param param_of(const char* json, bool integer = false) {
    ConfigNode n = ConfigNode::from_json(nlohmann::json::parse(std::string("{\"p\": ") + json + "}"), "cfg.json");
    return parse_param(n, "p", 0.0, integer);
}
}  // namespace

TEST_CASE("draws are pure functions of the seed and the key", "[dataset]") {
    Draw a(42), b(42), c(43);
    CHECK(a.uniform("objects[0].x") == b.uniform("objects[0].x"));
    CHECK(a.uniform("objects[0].x") != a.uniform("objects[1].x"));
    CHECK(a.uniform("objects[0].x") != c.uniform("objects[0].x"));
    // The order of draws does not matter: a key's value is the same before and after others.
    double first = a.uniform("depth");
    for (int i = 0; i < 10; ++i) a.uniform("k" + std::to_string(i));
    CHECK(a.uniform("depth") == first);
}

TEST_CASE("keyed draws are uniform and integer ranges cover their ends", "[dataset]") {
    // Mean of N uniforms: standard error sqrt(1/12/N) = 0.0029 for N = 10000; 4 sigma.
    const int N = 10000;
    Draw d(7);
    double sum = 0;
    for (int i = 0; i < N; ++i) sum += d.uniform("u" + std::to_string(i));
    CHECK(std::abs(sum / N - 0.5) < 4 * std::sqrt(1.0 / 12 / N));
    // Integer range [1, 3]: each value with p = 1/3, standard error sqrt(p (1 - p) / N) = 0.0047.
    Param p = param_of("[1, 3]", true);
    int counts[5] = {0, 0, 0, 0, 0};
    for (int i = 0; i < N; ++i) {
        long long v = d.integer(p, "n" + std::to_string(i));
        REQUIRE(v >= 1);
        REQUIRE(v <= 3);
        ++counts[v];
    }
    for (int v = 1; v <= 3; ++v) CHECK(std::abs(counts[v] / double(N) - 1.0 / 3) < 4 * std::sqrt(2.0 / 9 / N));
    // Extremes for validation.
    CHECK(Draw::extreme(false).value(p, "n") == 1);
    CHECK(Draw::extreme(true).value(p, "n") == 3);
}

TEST_CASE("item seeds do not collide", "[dataset]") {
    std::set<std::uint64_t> seen;
    for (std::uint64_t seed : {0ULL, 1ULL, 2ULL})
        for (std::uint64_t i = 0; i < 20000; ++i) seen.insert(item_seed(seed, i));
    CHECK(seen.size() == 60000);
}

TEST_CASE("parameters: fixed, ranges, choices and their errors", "[dataset]") {
    CHECK(param_of("0.5").kind == Param::Kind::Fixed);
    Param r = param_of("{\"range\": [0.2, 0.4]}");
    CHECK(r.kind == Param::Kind::Range);
    CHECK(r.min() == 0.2);
    CHECK(r.max() == 0.4);
    Param c = param_of("{\"choice\": [3, 1, 2]}");
    CHECK(c.min() == 1);
    CHECK(c.max() == 3);
    auto fails_with = [](const char* json, const std::string& text, bool integer = false) {
        try {
            param_of(json, integer);
        } catch (const InputError& e) {
            INFO(e.what());
            CHECK(std::string(e.what()).find(text) != std::string::npos);
            CHECK(std::string(e.what()).find("cfg.json: p") != std::string::npos);
            return;
        }
        FAIL("no error for " << json);
    };
    fails_with("[0.4, 0.2]", "inverted range");
    fails_with("{\"range\": [2, 1]}", "inverted range");
    fails_with("{\"choice\": []}", "non-empty");
    fails_with("[1, 2.5]", "integer", true);
    fails_with("\"big\"", "must be a number");
    fails_with("[1, 2, 3]", "[lo, hi]");
    CHECK_THROWS_AS(require_within(r, "cfg.json: p", 0.3, 1), InputError);
    CHECK_NOTHROW(require_within(r, "cfg.json: p", 0.2, 0.4));
}

TEST_CASE("the capture template: draws, checks and extremes", "[dataset]") {
    auto t = nlohmann::json::parse(R"({"render": {"samples_per_point": {"range": [16, 64]}},
                                       "scan": {"sensor_grid": {"choice": [[8, 8], [16, 16]]}},
                                       "sensor": {"photons_per_point": {"range": [0.0, 100.0]}}})");
    CHECK_NOTHROW(check_template(t, "cfg.json: capture"));
    Draw d(5);
    nlohmann::json a = resolve_template(t, d), b = resolve_template(t, d);
    CHECK(a == b);
    CHECK(a["render"]["samples_per_point"].is_number_integer());  // integer ends: integer draws
    long long spp = a["render"]["samples_per_point"];
    CHECK(spp >= 16);
    CHECK(spp <= 64);
    CHECK(a["scan"]["sensor_grid"].size() == 2);
    auto v = template_variants(t);
    REQUIRE(v.size() == 4);  // all low, all high, and each of the two choices
    CHECK(v[0]["render"]["samples_per_point"] == 16);
    CHECK(v[1]["render"]["samples_per_point"] == 64);
    CHECK(v[1]["scan"]["sensor_grid"] == nlohmann::json::parse("[16, 16]"));
    auto bad = nlohmann::json::parse(R"({"sensor": {"ambient_per_bin": {"range": [1, 0]}}})");
    try {
        check_template(bad, "cfg.json: capture");
        FAIL("no error");
    } catch (const InputError& e) {
        CHECK(std::string(e.what()).find("cfg.json: capture.sensor.ambient_per_bin.range") != std::string::npos);
    }
}
