#include "core/plugin.h"

#include <dlfcn.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <map>
#include <mutex>
#include <vector>

#include "core/error.h"

namespace nlos {

namespace {

// The candidates' paths, in the order plugin_symbol() tries them, each once.
std::vector<std::string> candidates(const std::string& file, const char* env, const char* built_path) {
    if (const char* e = std::getenv(env)) return {e};
    std::vector<std::string> out;
    auto add = [&](const std::string& p) {
        if (!p.empty() && std::find(out.begin(), out.end(), p) == out.end()) out.push_back(p);
    };
    if (built_path) add(built_path);
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) add((self.parent_path() / file).string());
    Dl_info info;
    if (dladdr(reinterpret_cast<void*>(&candidates), &info) && info.dli_fname && *info.dli_fname) {
        const std::filesystem::path lib = std::filesystem::absolute(info.dli_fname, ec);
        if (!ec) add((lib.parent_path() / file).string());
    }
    return out;
}

}  // namespace

void* plugin_symbol(const std::string& file, const char* env, const char* built_path, const char* symbol,
                    const std::string& what, bool global) {
    static std::mutex mutex;
    static std::map<std::string, void*> opened;  // file -> handle
    std::lock_guard<std::mutex> lock(mutex);
    void*& handle = opened[file];
    std::string tried, last_error;
    if (!handle)
        for (const std::string& p : candidates(file, env, built_path)) {
            tried += (tried.empty() ? "" : ", ") + p;
            if (::access(p.c_str(), F_OK) != 0) continue;
            handle = ::dlopen(p.c_str(), RTLD_NOW | (global ? RTLD_GLOBAL : RTLD_LOCAL));
            if (handle) break;
            const char* m = ::dlerror();
            last_error = m ? m : "cannot be opened";
        }
    if (!handle)
        throw Error(what + " needs the plugin " + file + ", which " +
                    (last_error.empty() ? "was not found" : "could not be opened (" + last_error + ")") +
                    " (looked at " + tried + "; set " + env + " to its path)");
    ::dlerror();
    void* sym = ::dlsym(handle, symbol);
    if (!sym) throw Error(what + ": the plugin " + file + " has no " + symbol);
    return sym;
}

}  // namespace nlos
