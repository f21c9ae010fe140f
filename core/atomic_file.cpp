#include "core/atomic_file.h"

#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <system_error>

#include "core/error.h"

namespace fs = std::filesystem;

namespace nlos {

void check_output_path(const std::string& path) {
    if (path.empty()) throw InputError("output", "empty output path");
    fs::path p(path);
    fs::path dir = p.parent_path();
    if (dir.empty()) dir = ".";
    std::error_code ec;
    if (!fs::is_directory(dir, ec)) throw InputError(path, "cannot write: directory '" + dir.string() + "' does not exist");
    if (fs::is_directory(p, ec)) throw InputError(path, "cannot write: is a directory");
    if (access(dir.c_str(), W_OK) != 0) throw InputError(path, "cannot write: directory '" + dir.string() + "' is not writable");
    if (fs::exists(p, ec) && access(p.c_str(), W_OK) != 0) throw InputError(path, "cannot write: file is not writable");
}

AtomicOutput::AtomicOutput(const std::string& target) : target_(target) {
    check_output_path(target);
    fs::path p(target);
    temp_ = (p.parent_path() / ("." + p.filename().string() + ".tmp" + std::to_string(getpid()))).string();
}

AtomicOutput::~AtomicOutput() {
    if (!committed_) {
        std::error_code ec;
        fs::remove(temp_, ec);
    }
}

void AtomicOutput::commit() {
    std::error_code ec;
    fs::rename(temp_, target_, ec);
    if (ec) throw Error(target_ + ": cannot rename temporary output into place: " + ec.message());
    committed_ = true;
}

}  // namespace nlos
