#include "core/yaml_json.h"

#include <cmath>
#include <cstdio>
#include <cstring>
#include <string>

namespace nlos {

static void format_float(double v, std::string& out) {
    if (std::isnan(v)) {
        out += ".nan";
        return;
    }
    if (std::isinf(v)) {
        out += v > 0 ? ".inf" : "-.inf";
        return;
    }
    char buf[40];
    std::snprintf(buf, sizeof buf, "%.9g", v);
    std::string s = buf;
    auto e = s.find_first_of("eE");
    std::string mant = e == std::string::npos ? s : s.substr(0, e);
    std::string exp = e == std::string::npos ? "" : s.substr(e);
    if (mant.find('.') == std::string::npos) mant += ".0";
    out += mant + exp;
}

static void emit(const nlohmann::json& j, std::string& out) {
    switch (j.type()) {
        case nlohmann::json::value_t::object: {
            out += '{';
            bool first = true;
            for (auto it = j.begin(); it != j.end(); ++it) {
                if (!first) out += ", ";
                first = false;
                out += nlohmann::json(it.key()).dump();
                out += ": ";
                emit(it.value(), out);
            }
            out += '}';
            break;
        }
        case nlohmann::json::value_t::array: {
            out += '[';
            for (std::size_t i = 0; i < j.size(); ++i) {
                if (i) out += ", ";
                emit(j[i], out);
            }
            out += ']';
            break;
        }
        case nlohmann::json::value_t::number_float: format_float(j.get<double>(), out); break;
        default: out += j.dump(); break;
    }
}

std::string to_yaml_flow(const nlohmann::json& j) {
    std::string out;
    emit(j, out);
    out += '\n';
    return out;
}

bool parse_yaml_flow(const std::string& text, nlohmann::json& out) {
    auto start = text.find_first_not_of(" \t\r\n");
    if (start == std::string::npos) {
        out = nlohmann::json::object();
        return true;
    }
    if (text[start] != '{' && text[start] != '[') return false;
    // YAML's special floats are not JSON: outside string literals, map them to null
    // (they only come from our own writer, for values that were not finite).
    std::string t;
    t.reserve(text.size());
    bool in_str = false;
    for (std::size_t i = 0; i < text.size(); ++i) {
        char c = text[i];
        if (in_str) {
            t += c;
            if (c == '\\' && i + 1 < text.size())
                t += text[++i];
            else if (c == '"')
                in_str = false;
            continue;
        }
        if (c == '"') {
            in_str = true;
            t += c;
            continue;
        }
        bool matched = false;
        for (const char* tok : {"-.inf", ".inf", ".nan"}) {
            std::size_t n = std::strlen(tok);
            if (text.compare(i, n, tok) == 0) {
                t += "null";
                i += n - 1;
                matched = true;
                break;
            }
        }
        if (!matched) t += c;
    }
    auto j = nlohmann::json::parse(t, nullptr, false);
    if (j.is_discarded()) return false;
    out = std::move(j);
    return true;
}

}  // namespace nlos
