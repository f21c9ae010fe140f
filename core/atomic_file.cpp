#include "core/atomic_file.h"

#include <signal.h>
#include <unistd.h>

#include <atomic>
#include <csignal>
#include <cstdio>
#include <cstring>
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
    if (!fs::is_directory(dir, ec))
        throw InputError(path, "cannot write: directory '" + dir.string() + "' does not exist");
    if (fs::is_directory(p, ec)) throw InputError(path, "cannot write: is a directory");
    if (access(dir.c_str(), W_OK) != 0)
        throw InputError(path, "cannot write: directory '" + dir.string() + "' is not writable");
    if (fs::exists(p, ec) && access(p.c_str(), W_OK) != 0) throw InputError(path, "cannot write: file is not writable");
}

namespace {

// Live temporary files, for the signal handler: fixed slots (no allocation in the handler), each
// claimed by compare-and-swap. state: 0 free, 1 being filled or emptied, 2 live.
constexpr int kSlots = 256;
// Every member initialised, so that the table is constant-initialised (zero pages of .bss): with
// `path` left uninitialised it was filled at start-up, 1 MiB of page faults in every run.
struct Slot {
    std::atomic<int> state{0};
    char path[4096]{};
};
Slot g_slots[kSlots];

int claim_slot(const std::string& path) {
    if (path.size() >= sizeof(Slot::path)) return -1;
    for (int i = 0; i < kSlots; ++i) {
        int expected = 0;
        if (g_slots[i].state.compare_exchange_strong(expected, 1)) {
            std::memcpy(g_slots[i].path, path.c_str(), path.size() + 1);
            g_slots[i].state.store(2, std::memory_order_release);
            return i;
        }
    }
    return -1;  // more than kSlots at once: still removed by the destructor, not on a signal
}

void free_slot(int i) {
    if (i >= 0) g_slots[i].state.store(0, std::memory_order_release);
}

extern "C" void on_fatal_signal(int sig) {
    for (int i = 0; i < kSlots; ++i)
        if (g_slots[i].state.load(std::memory_order_acquire) == 2) ::unlink(g_slots[i].path);
    const char msg[] = "\nnlos: interrupted; partial output removed\n";
    ssize_t ignored = ::write(2, msg, sizeof msg - 1);
    (void)ignored;
    std::signal(sig, SIG_DFL);
    std::raise(sig);
}

}  // namespace

TempFile::TempFile(std::string path) : path_(std::move(path)), slot_(claim_slot(path_)) {}

TempFile::~TempFile() {
    if (slot_ < 0 && path_.empty()) return;
    if (!path_.empty()) {
        std::error_code ec;
        fs::remove(path_, ec);
    }
    free_slot(slot_);
}

void TempFile::release() {
    free_slot(slot_);
    slot_ = -1;
    path_.clear();
}

void install_signal_cleanup() {
    for (int sig : {SIGINT, SIGTERM, SIGHUP}) {
        struct sigaction sa {};
        sa.sa_handler = on_fatal_signal;
        sigemptyset(&sa.sa_mask);
        sa.sa_flags = SA_RESETHAND;
        sigaction(sig, &sa, nullptr);
    }
}

static std::string temp_name(const std::string& target) {
    fs::path p(target);
    return (p.parent_path() / ("." + p.filename().string() + ".tmp" + std::to_string(getpid()))).string();
}

AtomicOutput::AtomicOutput(const std::string& target)
    : target_((check_output_path(target), target)), temp_(temp_name(target)), guard_(temp_) {}

AtomicOutput::~AtomicOutput() = default;  // guard_ removes the temporary unless committed

void AtomicOutput::commit() {
    std::error_code ec;
    fs::rename(temp_, target_, ec);
    if (ec) throw Error(target_ + ": cannot rename temporary output into place: " + ec.message());
    guard_.release();
    committed_ = true;
}

}  // namespace nlos
