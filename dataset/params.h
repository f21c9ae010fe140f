// Randomised parameters of a dataset config and the keyed random draws that make item i a pure
// function of (dataset seed, i).
//
// A parameter is a number (fixed), [lo, hi] or {"range": [lo, hi]} (uniform; integers when the
// parameter is an integer), or {"choice": [a, b, ...]} (one of the values, equally likely).
// Every draw is keyed by the parameter's name: the value of "objects[1].depth" depends only on the
// item's seed and that name, so adding or removing a parameter never shifts the others.
#pragma once
#include <cstdint>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "core/config.h"

namespace nlos::dataset {

struct Param {
    enum class Kind { Fixed, Range, Choice };
    Kind kind = Kind::Fixed;
    double lo = 0, hi = 0;        // Fixed: lo == hi
    std::vector<double> choices;  // Choice
    bool integer = false;
    double min() const;
    double max() const;
    nlohmann::json to_json() const;
};

// Parses `key` of `n` (absent: fixed `def`). InputError naming the file and field for a value of
// the wrong shape, a non-finite or inverted range, an empty choice, or a non-integer where an
// integer is needed.
Param parse_param(ConfigNode& n, const std::string& key, double def, bool integer = false);
// InputError at `where` unless every value `p` can take lies in [lo, hi].
void require_within(const Param& p, const std::string& where, double lo, double hi);

// splitmix64 of the dataset seed and the item index: the item's seed.
std::uint64_t item_seed(std::uint64_t dataset_seed, std::uint64_t item);
std::uint64_t hash_key(const std::string& key);  // FNV-1a 64

class Draw {
public:
    explicit Draw(std::uint64_t seed) : seed_(seed) {}
    // Every parameter at its lowest (mode Low) or highest (High) value: for validating a config's
    // extremes without drawing.
    enum class Mode { Random, Low, High };
    static Draw extreme(bool high) {
        Draw d(0);
        d.mode_ = high ? Mode::High : Mode::Low;
        return d;
    }

    double uniform(const std::string& key) const;  // [0, 1), a pure function of (seed, key)
    double value(const Param& p, const std::string& key) const;
    long long integer(const Param& p, const std::string& key) const { return static_cast<long long>(value(p, key)); }
    std::size_t index(std::size_t n, const std::string& key) const;  // in [0, n)
    std::uint64_t seed() const { return seed_; }
    Mode mode() const { return mode_; }

private:
    std::uint64_t seed_;
    Mode mode_ = Mode::Random;
};

// The capture template: a capture config (the README's schema, without "scene" and "output") in
// which any value may be {"range": [lo, hi]} or {"choice": [...]} (choices may be any JSON).
// check_template throws InputError ("<where>.<path>.range") for malformed nodes.
void check_template(const nlohmann::json& t, const std::string& where, const std::string& path = "");
// The template with every range / choice drawn (key: the node's path).
nlohmann::json resolve_template(const nlohmann::json& t, const Draw& d, const std::string& path = "capture");
// The template at its extremes: all ranges low and first choices, all high and last choices,
// and each choice's every value with the rest low; parsed before rendering to validate a config.
std::vector<nlohmann::json> template_variants(const nlohmann::json& t);

}  // namespace nlos::dataset
