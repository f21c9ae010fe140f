#include "dataset/params.h"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "core/error.h"
#include "render/sampling.h"

namespace nlos::dataset {

namespace {
std::string num(double v) {
    std::ostringstream o;
    o << v;
    return o.str();
}
bool is_int_value(double v) { return std::isfinite(v) && std::floor(v) == v; }
}  // namespace

double Param::min() const {
    if (kind == Kind::Choice) return *std::min_element(choices.begin(), choices.end());
    return lo;
}
double Param::max() const {
    if (kind == Kind::Choice) return *std::max_element(choices.begin(), choices.end());
    return hi;
}
nlohmann::json Param::to_json() const {
    if (kind == Kind::Fixed) return lo;
    if (kind == Kind::Range) return {{"range", {lo, hi}}};
    return {{"choice", choices}};
}

Param parse_param(ConfigNode& n, const std::string& key, double def, bool integer) {
    Param p;
    p.integer = integer;
    p.lo = p.hi = def;
    if (!n.has(key)) return p;
    const nlohmann::json& j = n.raw(key);
    const std::string where = n.where(key);
    auto number = [&](const nlohmann::json& v, const std::string& w) {
        if (!v.is_number())
            throw InputError(w, "must be a number, [lo, hi], {\"range\": [lo, hi]} or {\"choice\": [...]}");
        double x = v.get<double>();
        if (!std::isfinite(x)) throw InputError(w, "must be finite");
        if (integer && !is_int_value(x)) throw InputError(w, "must be an integer, got " + num(x));
        return x;
    };
    auto range = [&](const nlohmann::json& r, const std::string& w) {
        if (!r.is_array() || r.size() != 2) throw InputError(w, "a range must be [lo, hi]");
        p.kind = Param::Kind::Range;
        p.lo = number(r[0], w);
        p.hi = number(r[1], w);
        if (p.lo > p.hi) throw InputError(w, "inverted range [" + num(p.lo) + ", " + num(p.hi) + "]");
    };
    if (j.is_number()) {
        p.lo = p.hi = number(j, where);
    } else if (j.is_array()) {
        range(j, where);
    } else if (j.is_object() && j.size() == 1 && j.contains("range")) {
        range(n.child(key).raw("range"), where + ".range");
    } else if (j.is_object() && j.size() == 1 && j.contains("choice")) {
        const auto& c = n.child(key).raw("choice");
        if (!c.is_array() || c.empty()) throw InputError(where + ".choice", "must be a non-empty list of numbers");
        p.kind = Param::Kind::Choice;
        for (std::size_t i = 0; i < c.size(); ++i) p.choices.push_back(number(c[i], where + ".choice"));
        p.lo = p.min();
        p.hi = p.max();
    } else {
        throw InputError(where, "must be a number, [lo, hi], {\"range\": [lo, hi]} or {\"choice\": [...]}");
    }
    return p;
}

void require_within(const Param& p, const std::string& where, double lo, double hi) {
    if (p.min() < lo || p.max() > hi) {
        std::string rng = p.kind == Param::Kind::Fixed ? num(p.lo) : "[" + num(p.min()) + ", " + num(p.max()) + "]";
        throw InputError(where, "must lie in [" + num(lo) + ", " + num(hi) + "], got " + rng);
    }
}

std::uint64_t item_seed(std::uint64_t dataset_seed, std::uint64_t item) {
    return render::mix64(render::mix64(dataset_seed) ^ render::mix64(item + 0x632BE59BD9B4E019ULL));
}

std::uint64_t hash_key(const std::string& key) {
    std::uint64_t h = 1469598103934665603ULL;
    for (unsigned char c : key) {
        h ^= c;
        h *= 1099511628211ULL;
    }
    return h;
}

double Draw::uniform(const std::string& key) const {
    if (mode_ == Mode::Low) return 0.0;
    if (mode_ == Mode::High) return std::nextafter(1.0, 0.0);
    std::uint64_t k = hash_key(key);
    render::Pcg32 rng(render::mix64(seed_ ^ k), k);
    return rng.uniform();
}

double Draw::value(const Param& p, const std::string& key) const {
    switch (p.kind) {
        case Param::Kind::Fixed: return p.lo;
        case Param::Kind::Choice: return p.choices[index(p.choices.size(), key)];
        case Param::Kind::Range: break;
    }
    if (mode_ != Mode::Random) return mode_ == Mode::High ? p.hi : p.lo;
    double u = uniform(key);
    if (p.integer) {
        double span = p.hi - p.lo + 1;
        return std::min(p.hi, p.lo + std::floor(u * span));
    }
    return p.lo + u * (p.hi - p.lo);
}

std::size_t Draw::index(std::size_t n, const std::string& key) const {
    if (n == 0) return 0;
    if (mode_ == Mode::Low) return 0;
    if (mode_ == Mode::High) return n - 1;
    return std::min(n - 1, static_cast<std::size_t>(uniform(key) * static_cast<double>(n)));
}

namespace {
bool is_range_node(const nlohmann::json& j) { return j.is_object() && j.size() == 1 && j.contains("range"); }
bool is_choice_node(const nlohmann::json& j) { return j.is_object() && j.size() == 1 && j.contains("choice"); }
std::string join(const std::string& path, const std::string& key) { return path.empty() ? key : path + "." + key; }
}  // namespace

void check_template(const nlohmann::json& t, const std::string& where, const std::string& path) {
    auto at = [&](const std::string& p) { return where + "." + p; };
    if (is_range_node(t)) {
        const auto& r = t.at("range");
        std::string w = at(join(path, "range"));
        if (!r.is_array() || r.size() != 2 || !r[0].is_number() || !r[1].is_number())
            throw InputError(w, "a range must be [lo, hi] of two numbers");
        double lo = r[0].get<double>(), hi = r[1].get<double>();
        if (!std::isfinite(lo) || !std::isfinite(hi)) throw InputError(w, "must be finite");
        if (lo > hi) throw InputError(w, "inverted range [" + num(lo) + ", " + num(hi) + "]");
        return;
    }
    if (is_choice_node(t)) {
        const auto& c = t.at("choice");
        if (!c.is_array() || c.empty()) throw InputError(at(join(path, "choice")), "must be a non-empty list");
        return;
    }
    if (t.is_object())
        for (auto it = t.begin(); it != t.end(); ++it) check_template(it.value(), where, join(path, it.key()));
    else if (t.is_array())
        for (std::size_t i = 0; i < t.size(); ++i) check_template(t[i], where, path + "[" + std::to_string(i) + "]");
}

nlohmann::json resolve_template(const nlohmann::json& t, const Draw& d, const std::string& path) {
    if (is_range_node(t)) {
        const auto& r = t.at("range");
        Param p;
        p.kind = Param::Kind::Range;
        p.lo = r[0].get<double>();
        p.hi = r[1].get<double>();
        p.integer = r[0].is_number_integer() && r[1].is_number_integer();
        double v = d.value(p, path);
        if (p.integer) return static_cast<long long>(v);
        return v;
    }
    if (is_choice_node(t)) {
        const auto& c = t.at("choice");
        return c[d.index(c.size(), path)];
    }
    if (t.is_object()) {
        nlohmann::json out = nlohmann::json::object();
        for (auto it = t.begin(); it != t.end(); ++it)
            out[it.key()] = resolve_template(it.value(), d, path + "." + it.key());
        return out;
    }
    if (t.is_array()) {
        nlohmann::json out = nlohmann::json::array();
        for (std::size_t i = 0; i < t.size(); ++i)
            out.push_back(resolve_template(t[i], d, path + "[" + std::to_string(i) + "]"));
        return out;
    }
    return t;
}

namespace {
// Resolves with ranges at one end and choice `pick` (-1 first, -2 last) except the node at
// `target`, which takes value `target_index`.
nlohmann::json extreme(const nlohmann::json& t, bool high, const std::string& path, const std::string& target,
                       std::size_t target_index) {
    if (is_range_node(t)) return t.at("range")[high ? 1 : 0];
    if (is_choice_node(t)) {
        const auto& c = t.at("choice");
        if (path == target) return c[target_index];
        return c[high ? c.size() - 1 : 0];
    }
    if (t.is_object()) {
        nlohmann::json out = nlohmann::json::object();
        for (auto it = t.begin(); it != t.end(); ++it)
            out[it.key()] = extreme(it.value(), high, path + "." + it.key(), target, target_index);
        return out;
    }
    if (t.is_array()) {
        nlohmann::json out = nlohmann::json::array();
        for (std::size_t i = 0; i < t.size(); ++i)
            out.push_back(extreme(t[i], high, path + "[" + std::to_string(i) + "]", target, target_index));
        return out;
    }
    return t;
}
void choice_paths(const nlohmann::json& t, const std::string& path,
                  std::vector<std::pair<std::string, std::size_t>>& out) {
    if (is_range_node(t)) return;
    if (is_choice_node(t)) {
        out.push_back({path, t.at("choice").size()});
        return;
    }
    if (t.is_object())
        for (auto it = t.begin(); it != t.end(); ++it) choice_paths(it.value(), path + "." + it.key(), out);
    else if (t.is_array())
        for (std::size_t i = 0; i < t.size(); ++i) choice_paths(t[i], path + "[" + std::to_string(i) + "]", out);
}
}  // namespace

std::vector<nlohmann::json> template_variants(const nlohmann::json& t) {
    std::vector<nlohmann::json> v{extreme(t, false, "", "", 0), extreme(t, true, "", "", 0)};
    std::vector<std::pair<std::string, std::size_t>> choices;
    choice_paths(t, "", choices);
    for (auto& [path, n] : choices)
        for (std::size_t k = 0; k < n && v.size() < 256; ++k) v.push_back(extreme(t, false, "", path, k));
    return v;
}

}  // namespace nlos::dataset
