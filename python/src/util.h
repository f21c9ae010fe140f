// Shared pieces of the bindings: the Python objects around Capture and Volume, JSON <-> Python,
// keyword-argument parsing with the CLI's checks, and the mapping of the library's errors.
#pragma once
#include <map>
#include <memory>
#include <mutex>
#include <set>
#include <string>
#include <vector>

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <nlohmann/json.hpp>

#include "core/capture.h"
#include "core/capture_io.h"
#include "core/error.h"
#include "core/volume.h"

namespace nlos::pyglue {

namespace py = pybind11;

// nlos.Capture: the C++ capture (H shared with numpy, never copied) and where it came from.
struct CaptureObj {
    std::shared_ptr<Capture> c = std::make_shared<Capture>();
    std::string path;      // the file it was read from or last written to ("" for a fresh render)
    MatReadOptions mat;    // the .mat options it was read with (recorded by recon like the CLI's)
    py::dict bounces;      // per_bounce renders: order -> Capture
    nlohmann::json stats;  // renders: paths, rays, seconds of tracing (null otherwise)
};

// nlos.Volume
struct VolumeObj {
    std::shared_ptr<Volume> v = std::make_shared<Volume>();
};

// Held around every library call of the module that opens an HDF5 file (reading or writing
// captures and volumes, the analyses that read or write them). Where the probe helper cannot run,
// a read first opens the file in a forked child (core/hdf5_probe_process.cpp), and libhdf5 (built
// thread-safe, with one global lock) can only finish there if no other thread held that lock at
// the fork: two Python threads reading, or one reading while another writes, would otherwise
// stall the child until its 10 s limit and refuse a sound file as damaged. Taken on the worker thread of run_call (never with the GIL).
std::mutex& hdf5_mutex();

// JSON <-> Python (dict, list, str, int, float, bool, None).
py::object to_python(const nlohmann::json& j);
nlohmann::json from_python(py::handle h, const std::string& where);

// A library InputError as a Python exception: FileNotFoundError when it names one of `paths`
// (the files the call was given or derived) and that path does not exist, else ValueError; the
// message is the CLI's ("error: " left out).
[[noreturn]] void raise_input_error(const InputError& e, const std::vector<std::string>& paths);

// Runs f, turning InputErrors into raise_input_error(e, paths).
template <class F>
auto guarded(const std::vector<std::string>& paths, F&& f) -> decltype(f()) {
    try {
        return f();
    } catch (const InputError& e) { raise_input_error(e, paths); }
}

// A path argument: str or os.PathLike (os.fspath), else TypeError naming `what`.
std::string fspath(py::handle h, const std::string& what);

// Keyword arguments read by name with type checks, so that a misspelt keyword is a TypeError
// (listing the accepted ones) rather than silently ignored. `flag(name)` is the CLI spelling used
// in value errors ("--nx").
class Kwargs {
public:
    Kwargs(py::dict d, std::string function) : d_(std::move(d)), fn_(std::move(function)) {}
    bool has(const std::string& name);  // present and not None; marks it known
    double number(const std::string& name, double def, bool allow_auto = false);
    long long integer(const std::string& name, long long def, long long min = std::numeric_limits<long long>::min());
    // integer(), its TypeError saying "an integer or None" (for a keyword whose None means unset).
    long long integer_or_none(const std::string& name, long long def,
                              long long min = std::numeric_limits<long long>::min());
    bool boolean(const std::string& name, bool def);
    std::string string(const std::string& name, const std::string& def);
    std::vector<double> numbers(const std::string& name, const std::vector<double>& def, std::size_t len = 0);
    std::vector<int> integers(const std::string& name, const std::vector<int>& def, std::size_t len = 0);
    std::vector<std::string> strings(const std::string& name, const std::vector<std::string>& def);
    // TypeError for any keyword that no getter asked for.
    void finish() const;
    static std::string flag(const std::string& name);

private:
    py::object get(const std::string& name);
    py::dict d_;
    std::string fn_;
    std::set<std::string> known_;
};

}  // namespace nlos::pyglue
