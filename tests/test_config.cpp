// Strict config access: unknown keys, wrong types and malformed files are errors naming the key.
#include <catch2/catch.hpp>

#include <filesystem>
#include <fstream>

#include "core/config.h"
#include "core/error.h"
#include "test_files.h"

using namespace nlos;

static std::string write_tmp(const std::string& name, const std::string& text) {
    static const test::ScratchDir dir("test_config");
    std::string p = dir / name;
    std::ofstream(p) << text;
    return p;
}

static std::string message_of(const std::function<void()>& f) {
    try {
        f();
    } catch (const InputError& e) { return e.what(); }
    return "";
}

TEST_CASE("typed getters read values and defaults", "[config]") {
    auto c = ConfigNode::from_json(nlohmann::json::parse(R"({"a": 3, "b": {"c": [1, 2.5]}, "s": "x", "f": true})"),
                                   "cfg.json");
    CHECK(c.get_int("a", 0) == 3);
    CHECK(c.get_number("missing", 7.5) == 7.5);
    auto b = c.child("b");
    CHECK(b.get_numbers("c", {}, 2) == std::vector<double>{1, 2.5});
    CHECK(c.get_string("s", "") == "x");
    CHECK(c.get_bool("f", false));
    CHECK_NOTHROW(c.check_unused());
}

TEST_CASE("an unknown key anywhere in the tree is reported with its path", "[config][errors]") {
    auto c = ConfigNode::from_json(nlohmann::json::parse(R"({"time": {"bins": 4, "bin_widht_ps": 32}})"), "cap.json");
    auto t = c.child("time");
    t.get_int("bins", 0);
    t.get_number("bin_width_ps", 32);
    std::string m = message_of([&] { c.check_unused(); });
    CHECK(m == "cap.json: time.bin_widht_ps: unknown key");
}

TEST_CASE("wrong types name the key and the expected type", "[config][errors]") {
    auto c =
        ConfigNode::from_json(nlohmann::json::parse(R"({"bins": "many", "grid": [1, 2, 3], "n": 2.5})"), "cap.json");
    CHECK(message_of([&] { c.get_int("bins", 0); }) == "cap.json: bins: expected an integer, got string");
    CHECK(message_of([&] { c.get_ints("grid", {}, 2); }) == "cap.json: grid: expected 2 integers, got 3");
    CHECK(message_of([&] { c.get_int("n", 0); }).find("expected an integer") != std::string::npos);
    CHECK(message_of([&] { c.require_string("scene"); }) == "cap.json: scene: required key is missing");
}

TEST_CASE("malformed and missing files are reported with line and column", "[config][errors]") {
    auto p = write_tmp("bad.json", "{\n  \"a\": 1,\n  \"b\": ]\n}\n");
    std::string m = message_of([&] { ConfigNode::load(p); });
    CHECK(m.find(p + ":3:") == 0);
    CHECK(m.find("malformed JSON") != std::string::npos);
    CHECK(message_of([&] { ConfigNode::load("/no/such/config.json"); }) ==
          "/no/such/config.json: cannot open config file");
}
