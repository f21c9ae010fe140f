#include "python/src/util.h"

#include <cmath>
#include <filesystem>

namespace nlos::pyglue {

std::mutex& hdf5_mutex() {
    static std::mutex m;
    return m;
}

py::object to_python(const nlohmann::json& j) {
    switch (j.type()) {
        case nlohmann::json::value_t::null: return py::none();
        case nlohmann::json::value_t::boolean: return py::bool_(j.get<bool>());
        case nlohmann::json::value_t::number_integer: return py::int_(j.get<long long>());
        case nlohmann::json::value_t::number_unsigned: return py::int_(j.get<unsigned long long>());
        case nlohmann::json::value_t::number_float: return py::float_(j.get<double>());
        case nlohmann::json::value_t::string: return py::str(j.get_ref<const std::string&>());
        case nlohmann::json::value_t::array: {
            py::list l(j.size());
            for (std::size_t i = 0; i < j.size(); ++i) l[i] = to_python(j[i]);
            return std::move(l);
        }
        case nlohmann::json::value_t::object: {
            py::dict d;
            for (auto it = j.begin(); it != j.end(); ++it) d[py::str(it.key())] = to_python(it.value());
            return std::move(d);
        }
        default: return py::none();
    }
}

nlohmann::json from_python(py::handle h, const std::string& where) {
    if (h.is_none()) return nullptr;
    if (py::isinstance<py::bool_>(h)) return h.cast<bool>();
    if (py::isinstance<py::int_>(h)) return h.cast<long long>();
    if (py::isinstance<py::float_>(h)) return h.cast<double>();
    if (py::isinstance<py::str>(h)) return h.cast<std::string>();
    if (py::isinstance<py::dict>(h)) {
        nlohmann::json o = nlohmann::json::object();
        for (auto kv : h.cast<py::dict>()) {
            if (!py::isinstance<py::str>(kv.first)) throw py::type_error(where + ": dictionary keys must be strings");
            std::string k = kv.first.cast<std::string>();
            o[k] = from_python(kv.second, where.empty() ? k : where + "." + k);
        }
        return o;
    }
    // numpy scalars and arrays, tuples, lists
    if (py::hasattr(h, "tolist") && !py::isinstance<py::list>(h)) return from_python(h.attr("tolist")(), where);
    if (py::isinstance<py::sequence>(h)) {
        nlohmann::json a = nlohmann::json::array();
        std::size_t i = 0;
        for (auto x : h.cast<py::sequence>()) a.push_back(from_python(x, where + "[" + std::to_string(i++) + "]"));
        return a;
    }
    throw py::type_error(where + ": cannot be stored as JSON (" + std::string(py::str(h.get_type().attr("__name__"))) +
                         ")");
}

void raise_input_error(const InputError& e, const std::vector<std::string>& paths) {
    std::error_code ec;
    bool missing = false;
    for (const std::string& p : paths)
        if (!p.empty() && e.where() == p && !std::filesystem::exists(p, ec)) missing = true;
    PyErr_SetString(missing ? PyExc_FileNotFoundError : PyExc_ValueError, e.what());
    throw py::error_already_set();
}

std::string fspath(py::handle h, const std::string& what) {
    if (py::isinstance<py::str>(h)) return h.cast<std::string>();
    py::module_ os = py::module_::import("os");
    try {
        py::object s = os.attr("fspath")(h);
        if (py::isinstance<py::str>(s)) return s.cast<std::string>();
        if (py::isinstance<py::bytes>(s)) return s.cast<std::string>();
    } catch (py::error_already_set&) {}
    throw py::type_error(what + " must be a path (str or os.PathLike), got " +
                         std::string(py::str(h.get_type().attr("__name__"))));
}

// --- Kwargs

std::string Kwargs::flag(const std::string& name) {
    std::string f = "--" + name;
    for (char& ch : f)
        if (ch == '_') ch = '-';
    return f;
}

py::object Kwargs::get(const std::string& name) {
    known_.insert(name);
    if (!d_.contains(name)) return py::none();
    return d_[py::str(name)];
}

bool Kwargs::has(const std::string& name) { return !get(name).is_none(); }

namespace {
std::string type_name(py::handle h) { return py::str(h.get_type().attr("__name__")); }
bool is_bool(py::handle h) {
    if (py::isinstance<py::bool_>(h)) return true;
    std::string t = type_name(h);
    return t == "bool_" || t == "bool";
}
bool is_integer(py::handle h) {
    if (is_bool(h)) return false;
    if (py::isinstance<py::int_>(h)) return true;
    return py::hasattr(h, "__index__") && !py::isinstance<py::float_>(h);
}
bool is_number(py::handle h) {
    if (is_bool(h)) return false;
    if (is_integer(h) || py::isinstance<py::float_>(h)) return true;
    return py::hasattr(h, "__float__") && !py::isinstance<py::str>(h);
}

// A value that is one scalar or a sequence of scalars, each passing `is` ("a number" / "numbers"
// in messages: `one` / `many`) and converted by `cast`; `len` > 0 asks for exactly that many.
template <class T, class Is, class Cast>
std::vector<T> scalars(const py::object& v, Is is, Cast cast, const char* one, const char* many, const std::string& fn,
                       const std::string& name, std::size_t len) {
    std::vector<T> out;
    if (is(v)) {
        out.push_back(cast(v));
    } else if (py::isinstance<py::sequence>(v) && !py::isinstance<py::str>(v)) {
        for (auto x : v.cast<py::sequence>()) {
            if (!is(x)) throw py::type_error(fn + ": " + name + " must be " + many + ", got a " + type_name(x));
            out.push_back(cast(x));
        }
    } else {
        throw py::type_error(fn + ": " + name + " must be " + one + " or a sequence of " + many + ", got " +
                             type_name(v));
    }
    if (len && out.size() != len)
        throw InputError(Kwargs::flag(name),
                         "expects " + std::to_string(len) + " values, got " + std::to_string(out.size()));
    return out;
}
}  // namespace

double Kwargs::number(const std::string& name, double def, bool allow_auto) {
    py::object v = get(name);
    if (v.is_none()) return def;
    if (allow_auto && py::isinstance<py::str>(v) && v.cast<std::string>() == "auto") return std::nan("");
    if (!is_number(v))
        throw py::type_error(fn_ + ": " + name + " must be a number" + (allow_auto ? " or 'auto'" : "") + ", got " +
                             type_name(v));
    return py::float_(v).cast<double>();
}

long long Kwargs::integer(const std::string& name, long long def, long long min) {
    py::object v = get(name);
    if (v.is_none()) return def;
    if (!is_integer(v)) throw py::type_error(fn_ + ": " + name + " must be an integer, got " + type_name(v));
    long long x = py::int_(v).cast<long long>();
    if (x < min) throw InputError(flag(name), "must be >= " + std::to_string(min) + ", got " + std::to_string(x));
    return x;
}

long long Kwargs::integer_or_none(const std::string& name, long long def, long long min) {
    py::object v = get(name);
    if (!v.is_none() && !is_integer(v))
        throw py::type_error(fn_ + ": " + name + " must be an integer or None, got " + type_name(v));
    return integer(name, def, min);
}

bool Kwargs::boolean(const std::string& name, bool def) {
    py::object v = get(name);
    if (v.is_none()) return def;
    if (!is_bool(v)) throw py::type_error(fn_ + ": " + name + " must be True or False, got " + type_name(v));
    return v.cast<bool>();
}

std::string Kwargs::string(const std::string& name, const std::string& def) {
    py::object v = get(name);
    if (v.is_none()) return def;
    if (!py::isinstance<py::str>(v)) throw py::type_error(fn_ + ": " + name + " must be a string, got " + type_name(v));
    return v.cast<std::string>();
}

std::vector<double> Kwargs::numbers(const std::string& name, const std::vector<double>& def, std::size_t len) {
    py::object v = get(name);
    if (v.is_none()) return def;
    auto cast = [](const py::object& x) { return py::float_(x).cast<double>(); };
    return scalars<double>(v, is_number, cast, "a number", "numbers", fn_, name, len);
}

std::vector<int> Kwargs::integers(const std::string& name, const std::vector<int>& def, std::size_t len) {
    py::object v = get(name);
    if (v.is_none()) return def;
    auto cast = [](const py::object& x) { return py::int_(x).cast<int>(); };
    return scalars<int>(v, is_integer, cast, "an integer", "integers", fn_, name, len);
}

std::vector<std::string> Kwargs::strings(const std::string& name, const std::vector<std::string>& def) {
    py::object v = get(name);
    if (v.is_none()) return def;
    std::vector<std::string> out;
    if (py::isinstance<py::str>(v)) return {v.cast<std::string>()};
    if (!py::isinstance<py::sequence>(v))
        throw py::type_error(fn_ + ": " + name + " must be a string or a sequence of them, got " + type_name(v));
    for (auto x : v.cast<py::sequence>()) out.push_back(fspath(x, fn_ + ": " + name));
    return out;
}

void Kwargs::finish() const {
    for (auto kv : d_) {
        std::string k = py::str(kv.first);
        if (!known_.count(k)) {
            std::string list;
            for (auto& n : known_) list += (list.empty() ? "" : ", ") + n;
            throw py::type_error(fn_ + " got an unexpected keyword argument '" + k + "' (accepted: " + list + ")");
        }
    }
}

}  // namespace nlos::pyglue
