// Strict JSON configuration access: every key read is recorded, and check_unused() turns any key
// nobody asked for into an InputError naming the file and the key path (pbrt's ReportUnused).
// Type mismatches name the key and the expected type.
#pragma once
#include <memory>
#include <set>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

namespace nlos {

class ConfigNode {
public:
    // Parses a JSON file; InputError on a missing or malformed file (with line and column).
    static ConfigNode load(const std::string& path);
    static ConfigNode from_json(const nlohmann::json& j, const std::string& file);

    bool has(const std::string& key) const;
    // Typed getters: the default is used when the key is absent; a present key of the wrong
    // type is an error.
    double get_number(const std::string& key, double def);
    double require_number(const std::string& key);
    long long get_int(const std::string& key, long long def);
    long long require_int(const std::string& key);
    bool get_bool(const std::string& key, bool def);
    std::string get_string(const std::string& key, const std::string& def);
    std::string require_string(const std::string& key);
    std::vector<double> get_numbers(const std::string& key, const std::vector<double>& def,
                                    std::size_t expected_len = 0);
    std::vector<long long> get_ints(const std::string& key, const std::vector<long long>& def,
                                    std::size_t expected_len = 0);
    // A nested object (empty object when absent).
    ConfigNode child(const std::string& key);
    // Raw access, marks the key used.
    const nlohmann::json& raw(const std::string& key);

    // Throws InputError for the first key never read in this node or any child obtained from it.
    void check_unused() const;
    // "file: a.b.key"
    std::string where(const std::string& key = "") const;
    const std::string& file() const { return file_; }
    const nlohmann::json& json() const { return *j_; }

private:
    ConfigNode(std::shared_ptr<const nlohmann::json> root, const nlohmann::json* j, std::string file, std::string path);
    const nlohmann::json* lookup(const std::string& key);
    std::shared_ptr<const nlohmann::json> root_;
    const nlohmann::json* j_;
    std::string file_, path_;
    std::shared_ptr<std::set<std::string>> used_;  // full key paths used, shared by the tree
};

}  // namespace nlos
