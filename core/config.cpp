#include "core/config.h"

#include <cmath>
#include <fstream>
#include <functional>
#include <sstream>

#include "core/error.h"

namespace nlos {

ConfigNode::ConfigNode(std::shared_ptr<const nlohmann::json> root, const nlohmann::json* j, std::string file,
                       std::string path)
    : root_(std::move(root)),
      j_(j),
      file_(std::move(file)),
      path_(std::move(path)),
      used_(std::make_shared<std::set<std::string>>()) {}

ConfigNode ConfigNode::load(const std::string& path) {
    std::ifstream in(path);
    if (!in) throw InputError(path, "cannot open config file");
    std::stringstream ss;
    ss << in.rdbuf();
    nlohmann::json j;
    try {
        j = nlohmann::json::parse(ss.str());
    } catch (const nlohmann::json::parse_error& e) {
        // e.byte is the offset of the error: turn it into line:column.
        std::string s = ss.str();
        std::size_t line = 1, col = 1;
        for (std::size_t i = 0; i + 1 < e.byte && i < s.size(); ++i) {
            if (s[i] == '\n') {
                ++line;
                col = 1;
            } else
                ++col;
        }
        throw InputError(path + ":" + std::to_string(line) + ":" + std::to_string(col), "malformed JSON");
    } catch (const nlohmann::json::exception& e) {
        // A number out of double's range (1e999) is JSON's grammar but no value: nlohmann reports it
        // as out_of_range.406.
        throw InputError(path, std::string("malformed JSON: ") + e.what());
    }
    if (!j.is_object()) throw InputError(path, "config must be a JSON object");
    return from_json(j, path);
}

ConfigNode ConfigNode::from_json(const nlohmann::json& j, const std::string& file) {
    auto root = std::make_shared<const nlohmann::json>(j);
    return ConfigNode(root, root.get(), file, "");
}

std::string ConfigNode::where(const std::string& key) const {
    std::string p = path_.empty() ? key : (key.empty() ? path_ : path_ + "." + key);
    return p.empty() ? file_ : file_ + ": " + p;
}

bool ConfigNode::has(const std::string& key) const { return j_->is_object() && j_->contains(key); }

const nlohmann::json* ConfigNode::lookup(const std::string& key) {
    if (!j_->is_object() || !j_->contains(key)) return nullptr;
    used_->insert(path_.empty() ? key : path_ + "." + key);
    return &(*j_)[key];
}

static const char* type_name(const nlohmann::json& v) { return v.type_name(); }

double ConfigNode::get_number(const std::string& key, double def) {
    auto v = lookup(key);
    if (!v) return def;
    if (!v->is_number()) throw InputError(where(key), std::string("expected a number, got ") + type_name(*v));
    double d = v->get<double>();
    if (!std::isfinite(d)) throw InputError(where(key), "must be finite");
    return d;
}

double ConfigNode::require_number(const std::string& key) {
    if (!has(key)) throw InputError(where(key), "required key is missing");
    return get_number(key, 0);
}

long long ConfigNode::get_int(const std::string& key, long long def) {
    auto v = lookup(key);
    if (!v) return def;
    if (v->is_number_integer()) return v->get<long long>();
    if (v->is_number_float()) {
        double d = v->get<double>();
        if (std::isfinite(d) && d == std::floor(d)) return static_cast<long long>(d);
    }
    throw InputError(where(key),
                     std::string("expected an integer, got ") + (v->is_number() ? v->dump() : type_name(*v)));
}

long long ConfigNode::require_int(const std::string& key) {
    if (!has(key)) throw InputError(where(key), "required key is missing");
    return get_int(key, 0);
}

bool ConfigNode::get_bool(const std::string& key, bool def) {
    auto v = lookup(key);
    if (!v) return def;
    if (!v->is_boolean()) throw InputError(where(key), std::string("expected true or false, got ") + type_name(*v));
    return v->get<bool>();
}

std::string ConfigNode::get_string(const std::string& key, const std::string& def) {
    auto v = lookup(key);
    if (!v) return def;
    if (!v->is_string()) throw InputError(where(key), std::string("expected a string, got ") + type_name(*v));
    return v->get<std::string>();
}

std::string ConfigNode::require_string(const std::string& key) {
    if (!has(key)) throw InputError(where(key), "required key is missing");
    return get_string(key, "");
}

std::vector<double> ConfigNode::get_numbers(const std::string& key, const std::vector<double>& def, std::size_t n) {
    auto v = lookup(key);
    if (!v) return def;
    if (!v->is_array()) throw InputError(where(key), std::string("expected an array of numbers, got ") + type_name(*v));
    if (n && v->size() != n)
        throw InputError(where(key), "expected " + std::to_string(n) + " numbers, got " + std::to_string(v->size()));
    std::vector<double> out;
    for (auto& e : *v) {
        if (!e.is_number()) throw InputError(where(key), std::string("expected numbers, found ") + type_name(e));
        double d = e.get<double>();
        if (!std::isfinite(d)) throw InputError(where(key), "must be finite");
        out.push_back(d);
    }
    return out;
}

std::vector<long long> ConfigNode::get_ints(const std::string& key, const std::vector<long long>& def, std::size_t n) {
    auto v = lookup(key);
    if (!v) return def;
    if (!v->is_array())
        throw InputError(where(key), std::string("expected an array of integers, got ") + type_name(*v));
    if (n && v->size() != n)
        throw InputError(where(key), "expected " + std::to_string(n) + " integers, got " + std::to_string(v->size()));
    std::vector<long long> out;
    for (auto& e : *v) {
        if (e.is_number_integer())
            out.push_back(e.get<long long>());
        else if (e.is_number_float() && e.get<double>() == std::floor(e.get<double>()))
            out.push_back((long long)e.get<double>());
        else
            throw InputError(where(key), "expected integers, found " + e.dump());
    }
    return out;
}

ConfigNode ConfigNode::child(const std::string& key) {
    static const nlohmann::json empty = nlohmann::json::object();
    auto v = lookup(key);
    if (v && !v->is_object()) throw InputError(where(key), std::string("expected an object, got ") + type_name(*v));
    ConfigNode c(root_, v ? v : &empty, file_, path_.empty() ? key : path_ + "." + key);
    c.used_ = used_;
    return c;
}

const nlohmann::json& ConfigNode::raw(const std::string& key) {
    auto v = lookup(key);
    if (!v) throw InputError(where(key), "required key is missing");
    return *v;
}

void ConfigNode::check_unused() const {
    // Walk this node's subtree; any key whose full path was never looked up is unknown.
    std::function<void(const nlohmann::json&, const std::string&)> walk = [&](const nlohmann::json& j,
                                                                              const std::string& p) {
        if (!j.is_object()) return;
        for (auto it = j.begin(); it != j.end(); ++it) {
            std::string full = p.empty() ? it.key() : p + "." + it.key();
            if (!used_->count(full)) throw InputError(file_ + ": " + full, "unknown key");
            if (it.value().is_object()) walk(it.value(), full);
        }
    };
    walk(*j_, path_);
}

}  // namespace nlos
