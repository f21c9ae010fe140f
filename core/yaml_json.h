// scene_info and volume `info` are YAML strings (tal's convention). We write them as JSON in flow
// style, which YAML parsers read, with floats always spelled the YAML 1.1 way PyYAML resolves
// ("1.0e-05", never "1e-05", which PyYAML would read as a string).
#pragma once
#include <string>

#include <nlohmann/json.hpp>

namespace nlos {

std::string to_yaml_flow(const nlohmann::json& j);
// Parses JSON/flow YAML written by to_yaml_flow (or any JSON). Returns false (and leaves `out`
// untouched) for block-style YAML, which we keep as raw text.
bool parse_yaml_flow(const std::string& text, nlohmann::json& out);

}  // namespace nlos
