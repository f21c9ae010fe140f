// The probe's process (hdf5_probe.h): the kept helper nlos-h5probe, or a fork of this process,
// and the memory of the files that probed clean.
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sstream>
#include <string>
#include <tuple>

#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/hdf5_probe.h"

extern char** environ;

namespace nlos {

namespace {
// CPU seconds a process has used (utime + stime of /proc/<pid>/stat), or -1.
double cpu_seconds(pid_t pid) {
    std::ifstream f("/proc/" + std::to_string(pid) + "/stat");
    std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
    std::size_t at = s.rfind(')');
    if (at == std::string::npos) return -1;
    std::istringstream in(s.substr(at + 2));
    std::string field;
    unsigned long long ut = 0, st = 0;
    for (int k = 3; k <= 15 && in >> field; ++k) {
        if (k == 14) ut = std::stoull(field);
        if (k == 15) st = std::stoull(field);
    }
    return static_cast<double>(ut + st) / static_cast<double>(sysconf(_SC_CLK_TCK));
}

// Waits up to `seconds` for the child to end (status in st): true if it did. A pidfd wakes the
// parent the moment the child exits; without one (an old kernel), waitpid is polled from 0.1 ms
// up to 20 ms apart.
bool wait_child(pid_t pid, int& st, double seconds) {
    const auto t0 = std::chrono::steady_clock::now();
    auto elapsed = [&] { return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(); };
#ifdef SYS_pidfd_open
    int fd = static_cast<int>(::syscall(SYS_pidfd_open, pid, 0));
    if (fd >= 0) {
        for (;;) {
            pollfd p{fd, POLLIN, 0};
            int left_ms = static_cast<int>(std::max(0.0, seconds - elapsed()) * 1000) + 1;
            int r = ::poll(&p, 1, left_ms);
            if (r < 0 && errno == EINTR) continue;
            if (r > 0 || elapsed() >= seconds || r < 0) break;
        }
        ::close(fd);
        pid_t r = waitpid(pid, &st, WNOHANG);
        while (r < 0 && errno == EINTR) r = waitpid(pid, &st, WNOHANG);
        return r == pid;
    }
#endif
    for (long wait_us = 100;; wait_us = std::min<long>(2 * wait_us, 20000)) {
        pid_t r = waitpid(pid, &st, WNOHANG);
        if (r == pid) return true;
        if (r < 0 && errno != EINTR) return false;
        if (elapsed() > seconds) return false;
        ::usleep(static_cast<useconds_t>(wait_us));
    }
}

// A file's identity and change times: a file that probed clean is not probed again in this process
// (a training loop's next epoch, a capture read twice) until it changes. Any write (or a new file
// under a reused inode) sets ctime to the current time, which the user cannot set back; but the
// kernel's file clock is coarse (a few ms), so a file changed in the same tick can keep its stamp.
// Only a file whose ctime was over a second old when it was probed is remembered: any later change
// gives it a later ctime.
struct FileStamp {
    dev_t dev = 0;
    ino_t ino = 0;
    off_t size = 0;
    long long mtime_ns = 0, ctime_ns = 0;
    bool operator<(const FileStamp& o) const {
        return std::tie(dev, ino, size, mtime_ns, ctime_ns) < std::tie(o.dev, o.ino, o.size, o.mtime_ns, o.ctime_ns);
    }
};

bool stamp_of(const std::string& path, FileStamp& s) {
    struct stat st;
    if (::stat(path.c_str(), &st) != 0) return false;
    timespec now{};
    ::clock_gettime(CLOCK_REALTIME, &now);
    s.dev = st.st_dev;
    s.ino = st.st_ino;
    s.size = st.st_size;
    s.mtime_ns = static_cast<long long>(st.st_mtim.tv_sec) * 1000000000LL + st.st_mtim.tv_nsec;
    s.ctime_ns = static_cast<long long>(st.st_ctim.tv_sec) * 1000000000LL + st.st_ctim.tv_nsec;
    const long long now_ns = static_cast<long long>(now.tv_sec) * 1000000000LL + now.tv_nsec;
    return s.ctime_ns < now_ns - 1000000000LL;  // settled: see above
}

// Every HDF5 file is opened first in another process, the probe (core/hdf5_probe.h says why): if
// it dies of a signal, exits abnormally, or is still busy after 10 s, the file is refused as damaged
// here. The probe is the helper nlos-h5probe (core/h5probe/main.cpp), started at this process's
// first read and kept; its socket and process are this process's, and a forked copy of this
// process starts its own. Where no helper can be started (NLOS_H5PROBE=fork, or no executable at
// NLOS_H5PROBE, at the built path, or beside this executable), each file is probed in a fork of
// this process instead, as before the helper: that costs the fork, and afterwards a copy-on-write
// fault on every page this process writes (a Python reader's 8.7 MiB read: 143 ms, against 21.8 ms
// with the helper; python/bench/hdf5_probe.py).
// (Python's bindings hold one lock over every call that touches HDF5, so their threads never fork
// a probe while another is inside libhdf5.)
std::mutex probed_mutex;
std::set<FileStamp> probed_clean;
std::size_t probes_run = 0;

// How one probe ended.
struct ProbeEnd {
    enum Kind { Clean, Signal, Exit, Busy, Stuck, None } kind = None;  // None: no probe could run
    int code = 0;                                                      // the signal, or the exit status
};

constexpr double kProbeSeconds = 10.0;

// The probe in a fork of this process.
ProbeEnd probe_by_fork(const std::string& path) {
    pid_t pid = fork();
    if (pid < 0) return {};  // no process to spare: read without the probe
    if (pid == 0) {
        // A crash ends the child as a signal: not through the host's crash handler (Python's
        // faulthandler, a test framework's), which would report it as the host's own.
        for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT, SIGALRM}) ::signal(sig, SIG_DFL);
        ::alarm(30);  // a backstop only: the parent decides at 10 s
        detail::hdf5_probe_walk(path.c_str());
        ::_exit(0);
    }
    // A child still running at 10 s is either looping in libhdf5 (it used the CPU) or blocked on a
    // lock that another thread of this process held at the fork (libhdf5's own, when another thread
    // was inside it: the child used no CPU).
    int st = 0;
    if (!wait_child(pid, st, kProbeSeconds)) {
        double cpu = cpu_seconds(pid);
        ::kill(pid, SIGKILL);
        while (waitpid(pid, &st, 0) < 0 && errno == EINTR) {}
        return {cpu >= 0 && cpu < 1.0 ? ProbeEnd::Stuck : ProbeEnd::Busy, 0};
    }
    if (WIFSIGNALED(st))
        return WTERMSIG(st) == SIGALRM ? ProbeEnd{ProbeEnd::Busy, 0} : ProbeEnd{ProbeEnd::Signal, WTERMSIG(st)};
    // The child ends with 0 whatever libhdf5 reported; anything else is an abnormal end (under
    // AddressSanitizer, a memory error inside libhdf5 exits with 1).
    if (WIFEXITED(st) && WEXITSTATUS(st) != 0) return {ProbeEnd::Exit, WEXITSTATUS(st)};
    return {ProbeEnd::Clean, 0};
}

// The helper's path: NLOS_H5PROBE if set ("fork": none), else the one built with this library,
// else nlos-h5probe beside this process's executable; "" if none is executable.
std::string helper_path() {
    if (const char* e = std::getenv("NLOS_H5PROBE")) {
        std::string p = e;
        return p != "fork" && ::access(p.c_str(), X_OK) == 0 ? p : std::string();
    }
#ifdef NLOS_H5PROBE_PATH
    if (::access(NLOS_H5PROBE_PATH, X_OK) == 0) return NLOS_H5PROBE_PATH;
#endif
    std::error_code ec;
    const std::filesystem::path self = std::filesystem::read_symlink("/proc/self/exe", ec);
    if (!ec) {
        const std::string p = (self.parent_path() / "nlos-h5probe").string();
        if (::access(p.c_str(), X_OK) == 0) return p;
    }
    return {};
}

// The running helper (under probed_mutex).
struct Helper {
    pid_t pid = -1, owner = -1;  // the helper, and the process that started it
    int fd = -1;                 // this end of its socket
    bool used = false;           // it has answered a probe (its libhdf5 has state from another file)
    bool unavailable = false;    // it could not be started: probe by fork from now on

    bool running() {
        if (pid > 0 && owner != ::getpid()) {  // inherited through a fork: the parent's, not ours
            ::close(fd);
            pid = -1;
            fd = -1;
        }
        return pid > 0;
    }
    bool start() {
        const std::string path = helper_path();
        if (path.empty()) return false;
        int sv[2];
        if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) return false;
        posix_spawn_file_actions_t fa;
        posix_spawnattr_t at;
        posix_spawn_file_actions_init(&fa);
        posix_spawn_file_actions_adddup2(&fa, sv[1], 0);
        posix_spawn_file_actions_adddup2(&fa, sv[1], 1);
        posix_spawnattr_init(&at);
        // Its own process group (a Ctrl-C at the terminal is for the reader, not its probe), no
        // blocked signals, and the default action for those a caller may have changed.
        sigset_t none, dfl;
        sigemptyset(&none);
        sigemptyset(&dfl);
        for (int sig : {SIGPIPE, SIGINT, SIGTERM, SIGHUP, SIGQUIT, SIGALRM, SIGCHLD}) sigaddset(&dfl, sig);
        posix_spawnattr_setflags(&at, POSIX_SPAWN_SETPGROUP | POSIX_SPAWN_SETSIGMASK | POSIX_SPAWN_SETSIGDEF);
        posix_spawnattr_setpgroup(&at, 0);
        posix_spawnattr_setsigmask(&at, &none);
        posix_spawnattr_setsigdefault(&at, &dfl);
        char* argv[] = {const_cast<char*>(path.c_str()), nullptr};
        pid_t p = -1;
        const int r = ::posix_spawn(&p, path.c_str(), &fa, &at, argv, environ);
        posix_spawn_file_actions_destroy(&fa);
        posix_spawnattr_destroy(&at);
        ::close(sv[1]);
        if (r != 0) {
            ::close(sv[0]);
            return false;
        }
        pid = p;
        owner = ::getpid();
        fd = sv[0];
        used = false;
        return true;
    }
    // Ends the helper (killed unless it is ending by itself) and returns its wait status, or -1.
    int reap(bool kill) {
        if (kill) ::kill(pid, SIGKILL);
        ::close(fd);
        int st = 0;
        pid_t r;
        while ((r = waitpid(pid, &st, 0)) < 0 && errno == EINTR) {}
        pid = -1;
        fd = -1;
        return r > 0 ? st : -1;
    }
    // One probe by the running helper.
    ProbeEnd probe(const std::string& path) {
        const double cpu0 = cpu_seconds(pid);
        const std::uint32_t n = static_cast<std::uint32_t>(path.size());
        std::string msg(reinterpret_cast<const char*>(&n), sizeof n);
        msg += path;
        const auto t0 = std::chrono::steady_clock::now();
        for (std::size_t sent = 0; sent < msg.size();) {
            ssize_t w = ::send(fd, msg.data() + sent, msg.size() - sent, MSG_NOSIGNAL);
            if (w < 0 && errno == EINTR) continue;
            if (w <= 0) return ended(reap(false));  // it is gone
            sent += static_cast<std::size_t>(w);
        }
        for (;;) {
            const double left =
                kProbeSeconds - std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
            pollfd pf{fd, POLLIN, 0};
            const int r = left > 0 ? ::poll(&pf, 1, static_cast<int>(left * 1000) + 1) : 0;
            if (r < 0 && errno == EINTR) continue;
            if (r == 0) {  // busy in libhdf5 (it used the CPU), or blocked (on the file: no verdict)
                const double cpu = cpu_seconds(pid);
                reap(true);
                return {cpu >= 0 && cpu0 >= 0 && cpu - cpu0 < 1.0 ? ProbeEnd::Stuck : ProbeEnd::Busy, 0};
            }
            char a = 0;
            ssize_t got = ::recv(fd, &a, 1, 0);
            if (got < 0 && errno == EINTR) continue;
            if (got == 1 && (a == 'k' || a == 'e')) {
                used = true;
                if (a == 'e') reap(false);  // it exits after a file libhdf5 reported errors in
                return {ProbeEnd::Clean, 0};
            }
            return ended(reap(false));  // closed without an answer: it died
        }
    }
    static ProbeEnd ended(int st) {
        if (st >= 0 && WIFSIGNALED(st)) return {ProbeEnd::Signal, WTERMSIG(st)};
        if (st >= 0 && WIFEXITED(st) && WEXITSTATUS(st) != 0) return {ProbeEnd::Exit, WEXITSTATUS(st)};
        return {ProbeEnd::Signal, 0};  // no status (reaped by someone else) or exited 0 unasked
    }
};
Helper helper;

// The probe of one file (under probed_mutex): by the helper, retried once in a fresh helper when
// one that had probed other files dies (the cause may be what an earlier file left in it).
ProbeEnd probe(const std::string& path) {
    for (int attempt = 0; !helper.unavailable; ++attempt) {
        if (!helper.running() && !helper.start()) {
            helper.unavailable = true;
            break;
        }
        const bool was_used = helper.used;
        ProbeEnd e = helper.probe(path);
        if ((e.kind == ProbeEnd::Signal || e.kind == ProbeEnd::Exit) && was_used && attempt == 0) continue;
        return e;
    }
    return probe_by_fork(path);
}

}  // namespace

namespace detail {
void probe_before_reading(const std::string& path) {
    FileStamp stamp;
    const bool stamped = stamp_of(path, stamp);  // false: not remembered either way
    std::lock_guard<std::mutex> lock(probed_mutex);
    if (stamped && probed_clean.count(stamp)) return;
    ++probes_run;
    const ProbeEnd e = probe(path);
    switch (e.kind) {
        case ProbeEnd::Busy:
            throw InputError(path, "damaged HDF5 metadata: libhdf5 did not finish reading it within 10 s");
        case ProbeEnd::Signal:
            throw InputError(path, std::string("damaged HDF5 metadata: libhdf5 crashed reading it (") +
                                       (e.code > 0 ? strsignal(e.code) : "the probe ended without an answer") + ")");
        case ProbeEnd::Exit:
            throw InputError(path, "damaged HDF5 metadata: libhdf5 failed reading it (the probe exited with " +
                                       std::to_string(e.code) + ")");
        case ProbeEnd::Stuck:
        case ProbeEnd::None: return;  // no verdict: read without the probe
        case ProbeEnd::Clean: break;
    }
    FileStamp after;  // unchanged while the probe read it
    if (stamped && stamp_of(path, after) && !(stamp < after) && !(after < stamp)) probed_clean.insert(stamp);
}
}  // namespace detail

std::size_t hdf5_probe_count() {
    std::lock_guard<std::mutex> lock(probed_mutex);
    return probes_run;
}

long hdf5_probe_helper_pid() {
    std::lock_guard<std::mutex> lock(probed_mutex);
    return helper.running() ? static_cast<long>(helper.pid) : 0;
}
}  // namespace nlos
