#include "core/hdf5_file.h"

#include <hdf5.h>
#include <poll.h>
#include <signal.h>
#include <spawn.h>
#include <sys/socket.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <mutex>
#include <set>
#include <sstream>
#include <tuple>

#include "core/error.h"
#include "core/hdf5_probe.h"
#include "core/memory.h"

extern char** environ;

namespace nlos {

namespace {
struct Silence {  // HDF5 prints error stacks by default; we report errors ourselves.
    Silence() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};
const Silence silence;

struct Handle {
    hid_t id;
    herr_t (*close)(hid_t);
    Handle(hid_t i, herr_t (*c)(hid_t)) : id(i), close(c) {}
    ~Handle() {
        if (id >= 0) close(id);
    }
    Handle(const Handle&) = delete;
    operator hid_t() const { return id; }
};

std::vector<std::size_t> space_dims(hid_t space) {
    if (H5Sget_simple_extent_type(space) == H5S_NULL) return {0};
    int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> d(rank > 0 ? rank : 0);
    if (rank > 0) H5Sget_simple_extent_dims(space, d.data(), nullptr);
    return std::vector<std::size_t>(d.begin(), d.end());
}
std::size_t count_of(const std::vector<std::size_t>& d) {
    if (d.size() == 1 && d[0] == 0) return 0;
    std::size_t n = 1;
    for (auto x : d) n *= x;
    return n;
}
// The element count of a dataset about to be read, checked: no overflow, and the array fits in
// memory (a damaged header can claim any dimensions).
std::size_t checked_count(const std::vector<std::size_t>& d, std::size_t elem_bytes, const std::string& where) {
    if (d.size() == 1 && d[0] == 0) return 0;
    double bytes = static_cast<double>(elem_bytes);
    std::size_t n = 1;
    for (auto x : d) {
        bytes *= static_cast<double>(x);
        n *= x;
    }
    if (!(bytes < 9.0e18)) throw InputError(where, "claims an impossible size");
    check_fits_in_memory(bytes, where, "this dataset");
    return n;
}

// A float type must be IEEE 754 binary16/32/64 (what numpy and h5py write): HDF5 converts from any
// layout it can describe, so a damaged type message (an exponent bias of 151) would read as
// plausible, wrongly scaled numbers.
void check_ieee(hid_t t, const std::string& where) {
    if (H5Tget_class(t) != H5T_FLOAT) return;
    std::size_t spos, epos, esize, mpos, msize;
    if (H5Tget_fields(t, &spos, &epos, &esize, &mpos, &msize) < 0) throw InputError(where, "has a damaged float type");
    const std::size_t size = H5Tget_size(t), bias = H5Tget_ebias(t);
    const bool ok = H5Tget_offset(t) == 0 && mpos == 0 && H5Tget_norm(t) == H5T_NORM_IMPLIED &&
                    ((size == 2 && spos == 15 && epos == 10 && esize == 5 && msize == 10 && bias == 15) ||
                     (size == 4 && spos == 31 && epos == 23 && esize == 8 && msize == 23 && bias == 127) ||
                     (size == 8 && spos == 63 && epos == 52 && esize == 11 && msize == 52 && bias == 1023));
    if (!ok) throw InputError(where, "has a float type that is not IEEE 754 (a damaged file?)");
}

// A dataset whose storage was never (completely) written reads back as fill values: a partial
// download or an interrupted writer looks like an empty capture. Refused: every chunk of a chunked
// dataset must exist, and a contiguous one must have storage.
void check_written(hid_t d, const std::vector<std::size_t>& dims, const std::string& where) {
    if (count_of(dims) == 0) return;
    Handle plist(H5Dget_create_plist(d), H5Pclose);
    H5D_layout_t layout = H5Pget_layout(plist);
    if (layout != H5D_COMPACT && H5Dget_storage_size(d) == 0)
        throw InputError(where, "was never written (an incomplete or damaged file)");
    if (layout == H5D_CONTIGUOUS || layout == H5D_COMPACT) {
        // The layout message records the stored size apart from the dataspace's dimensions: a
        // damaged dimension claims more values than are stored.
        Handle t(H5Dget_type(d), H5Tclose);
        const double need = static_cast<double>(count_of(dims)) * static_cast<double>(H5Tget_size(t));
        if (static_cast<double>(H5Dget_storage_size(d)) < need)
            throw InputError(where, "claims " + std::to_string(count_of(dims)) + " values but stores " +
                                        std::to_string(H5Dget_storage_size(d)) + " bytes (a damaged file)");
    }
    if (layout == H5D_CHUNKED) {
        int rank = H5Pget_chunk(plist, 0, nullptr);
        std::vector<hsize_t> chunk(rank > 0 ? rank : 0);
        if (rank <= 0 || H5Pget_chunk(plist, rank, chunk.data()) != rank || chunk.size() != dims.size())
            throw InputError(where, "has a damaged chunk layout");
        double total = 1;
        for (std::size_t k = 0; k < dims.size(); ++k) {
            if (chunk[k] == 0) throw InputError(where, "has a damaged chunk layout");
            total *= static_cast<double>((dims[k] + chunk[k] - 1) / chunk[k]);
        }
        hsize_t have = 0;
        if (H5Dget_num_chunks(d, H5S_ALL, &have) < 0)
            throw InputError(where, "cannot read its chunk index (damaged file?)");
        if (static_cast<double>(have) < total)
            throw InputError(where, "only " + std::to_string(have) + " of its " +
                                        std::to_string(static_cast<long long>(total)) +
                                        " chunks were ever written (an incomplete or damaged file)");
    } else if (layout == H5D_CONTIGUOUS) {
        // A contiguous dataset's storage lies in the file: one that claims more than the file holds
        // is truncated or has damaged dimensions (read, it would only fail, after the allocation).
        Handle f(H5Iget_file_id(d), H5Fclose);
        hsize_t file_bytes = 0;
        if (H5Fget_filesize(f, &file_bytes) >= 0 && H5Dget_storage_size(d) > file_bytes)
            throw InputError(where, "claims " + std::to_string(H5Dget_storage_size(d)) + " bytes in a file of " +
                                        std::to_string(file_bytes) + " (a truncated or damaged file)");
    } else if (layout != H5D_COMPACT) {
        throw InputError(where, "has an unsupported storage layout");
    }
}

hid_t complex_type() {
    hid_t t = H5Tcreate(H5T_COMPOUND, 2 * sizeof(float));
    H5Tinsert(t, "r", 0, H5T_NATIVE_FLOAT);
    H5Tinsert(t, "i", sizeof(float), H5T_NATIVE_FLOAT);
    return t;
}
// Dataset creation without object modification times: the same content gives the same bytes
// (as h5py writes by default), so files can be compared byte for byte.
struct UntimedDcpl {
    hid_t id;
    UntimedDcpl() : id(H5Pcreate(H5P_DATASET_CREATE)) { H5Pset_obj_track_times(id, 0); }
    ~UntimedDcpl() {
        if (id >= 0) H5Pclose(id);
    }
    UntimedDcpl(const UntimedDcpl&) = delete;
    operator hid_t() const { return id; }
};
hid_t make_space(const std::vector<std::size_t>& dims) {
    if (dims.empty()) return H5Screate(H5S_SCALAR);
    std::vector<hsize_t> d(dims.begin(), dims.end());
    return H5Screate_simple(static_cast<int>(d.size()), d.data(), nullptr);
}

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
}  // namespace

std::size_t hdf5_probe_count() {
    std::lock_guard<std::mutex> lock(probed_mutex);
    return probes_run;
}

long hdf5_probe_helper_pid() {
    std::lock_guard<std::mutex> lock(probed_mutex);
    return helper.running() ? static_cast<long>(helper.pid) : 0;
}

H5File::H5File(const std::string& path, Mode mode) : path_(path) {
    if (mode == Mode::Read) {
        if (!std::filesystem::exists(path)) throw InputError(path, "file does not exist");
        if (H5Fis_hdf5(path.c_str()) <= 0) throw InputError(path, "not an HDF5 file");
        probe_before_reading(path);
        id_ = H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
        if (id_ < 0) throw InputError(path, "cannot open HDF5 file");
    } else {
        id_ = H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
        if (id_ < 0) throw InputError(path, "cannot create file (is the directory writable?)");
    }
}

H5File::~H5File() {
    if (id_ >= 0) H5Fclose(id_);
}

bool H5File::has(const std::string& name) const { return H5Lexists(id_, name.c_str(), H5P_DEFAULT) > 0; }

std::vector<std::string> H5File::keys() const {
    std::vector<std::string> out;
    H5G_info_t info;
    if (H5Gget_info(id_, &info) < 0) return out;
    for (hsize_t i = 0; i < info.nlinks; ++i) {
        ssize_t n = H5Lget_name_by_idx(id_, ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
        if (n < 0) continue;
        std::string s(static_cast<std::size_t>(n) + 1, '\0');
        H5Lget_name_by_idx(id_, ".", H5_INDEX_NAME, H5_ITER_INC, i, s.data(), s.size(), H5P_DEFAULT);
        s.resize(static_cast<std::size_t>(n));
        out.push_back(s);
    }
    return out;
}

std::int64_t H5File::open_dataset(const std::string& name) const {
    if (!has(name)) throw InputError(where(name), "missing dataset");
    hid_t d = H5Dopen2(id_, name.c_str(), H5P_DEFAULT);
    if (d < 0) throw InputError(where(name), "is not a dataset");
    return d;
}

std::vector<std::size_t> H5File::dims(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    return space_dims(s);
}

bool H5File::is_null(const std::string& name) const {
    auto d = dims(name);
    return d.size() == 1 && d[0] == 0;
}

bool H5File::is_string(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle t(H5Dget_type(d), H5Tclose);
    return H5Tget_class(t) == H5T_STRING;
}

template <typename T>
static std::vector<T> read_numeric(hid_t file, const std::string& name, const std::string& where, hid_t memtype,
                                   std::vector<std::size_t>* dims_out, std::size_t expect_count = 0) {
    Handle d(H5Dopen2(file, name.c_str(), H5P_DEFAULT), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    Handle t(H5Dget_type(d), H5Tclose);
    auto dims = space_dims(s);
    H5T_class_t c = H5Tget_class(t);
    if (c != H5T_FLOAT && c != H5T_INTEGER && c != H5T_ENUM) throw InputError(where, "expected a numeric dataset");
    check_ieee(t, where);
    if (expect_count && count_of(dims) != expect_count)
        throw InputError(where, "expected a single value, found " + std::to_string(count_of(dims)));
    const std::size_t n = checked_count(dims, sizeof(T), where);
    if (n) check_written(d, dims, where);  // before the allocation: damaged dimensions cost nothing
    std::vector<T> out(n);
    if (!out.empty()) {
        if (c == H5T_ENUM) {  // read through the enum's base integer type
            Handle base(H5Tget_super(t), H5Tclose);
            std::vector<long long> tmp(out.size());
            Handle native(H5Tget_native_type(base, H5T_DIR_ASCEND), H5Tclose);
            std::vector<unsigned char> raw(out.size() * H5Tget_size(t));
            if (H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, raw.data()) < 0) throw InputError(where, "cannot read");
            std::size_t sz = H5Tget_size(t);
            if (sz != 1 && sz != 2 && sz != 4 && sz != 8) throw InputError(where, "an enum of unsupported size");
            bool sign = H5Tget_sign(base) == H5T_SGN_2;
            for (std::size_t i = 0; i < out.size(); ++i) {
                long long v = 0;
                if (sz == 1)
                    v = sign ? static_cast<long long>(reinterpret_cast<int8_t*>(raw.data())[i]) : raw[i];
                else if (sz == 2) {
                    int16_t x;
                    std::memcpy(&x, &raw[2 * i], 2);
                    v = sign ? x : static_cast<uint16_t>(x);
                } else if (sz == 4) {
                    int32_t x;
                    std::memcpy(&x, &raw[4 * i], 4);
                    v = sign ? x : static_cast<uint32_t>(x);
                } else {
                    int64_t x;
                    std::memcpy(&x, &raw[8 * i], 8);
                    v = x;
                }
                out[i] = static_cast<T>(v);
            }
        } else if (H5Dread(d, memtype, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0) {
            throw InputError(where, "cannot read (unsupported type?)");
        }
    }
    if (dims_out) *dims_out = dims;
    return out;
}

std::vector<float> H5File::read_float(const std::string& name, std::vector<std::size_t>* d) const {
    Handle check(open_dataset(name), H5Dclose);
    return read_numeric<float>(id_, name, where(name), H5T_NATIVE_FLOAT, d);
}

std::vector<double> H5File::read_double(const std::string& name, std::vector<std::size_t>* d) const {
    Handle check(open_dataset(name), H5Dclose);
    return read_numeric<double>(id_, name, where(name), H5T_NATIVE_DOUBLE, d);
}

std::vector<std::complex<float>> H5File::read_complex(const std::string& name,
                                                      std::vector<std::size_t>* dims_out) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle s(H5Dget_space(d), H5Sclose);
    Handle t(H5Dget_type(d), H5Tclose);
    if (H5Tget_class(t) != H5T_COMPOUND || H5Tget_nmembers(t) != 2)
        throw InputError(where(name), "expected a complex (compound r, i) dataset");
    for (unsigned k = 0; k < 2; ++k) {
        Handle m(H5Tget_member_type(t, k), H5Tclose);
        if (m < 0 || H5Tget_class(m) != H5T_FLOAT)
            throw InputError(where(name), "expected a complex dataset of two floats");
        check_ieee(m, where(name));
    }
    auto dims = space_dims(s);
    const std::size_t n = checked_count(dims, sizeof(std::complex<float>), where(name));
    if (n) check_written(d, dims, where(name));
    std::vector<std::complex<float>> out(n);
    Handle ct(complex_type(), H5Tclose);
    if (!out.empty() && H5Dread(d, ct, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        throw InputError(where(name), "cannot read complex data");
    if (dims_out) *dims_out = dims;
    return out;
}

long long H5File::read_int(const std::string& name) const {
    Handle check(open_dataset(name), H5Dclose);
    auto v = read_numeric<double>(id_, name, where(name), H5T_NATIVE_DOUBLE, nullptr, 1);
    if (v.size() != 1) throw InputError(where(name), "expected a single value");
    if (!(std::abs(v[0]) < 9.0e15) || v[0] != std::floor(v[0]))
        throw InputError(where(name), "expected an integer, found " + std::to_string(v[0]));
    return static_cast<long long>(v[0]);
}

double H5File::read_scalar(const std::string& name) const {
    Handle check(open_dataset(name), H5Dclose);
    auto v = read_numeric<double>(id_, name, where(name), H5T_NATIVE_DOUBLE, nullptr, 1);
    if (v.size() != 1) throw InputError(where(name), "expected a single value, found " + std::to_string(v.size()));
    return v[0];
}

std::string H5File::read_string(const std::string& name) const {
    Handle d(open_dataset(name), H5Dclose);
    Handle t(H5Dget_type(d), H5Tclose);
    Handle s(H5Dget_space(d), H5Sclose);
    if (H5Tget_class(t) != H5T_STRING) throw InputError(where(name), "expected a string");
    if (H5Sget_simple_extent_npoints(s) != 1) throw InputError(where(name), "expected a single string");
    if (H5Tis_variable_str(t) > 0) {
        detail::check_vlen_heap(d, id_, where(name));
        char* p = nullptr;
        Handle mt(H5Tcopy(H5T_C_S1), H5Tclose);
        H5Tset_size(mt, H5T_VARIABLE);
        H5Tset_cset(mt, H5Tget_cset(t));
        if (H5Dread(d, mt, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0) throw InputError(where(name), "cannot read string");
        std::string out = p ? p : "";
        H5free_memory(p);
        return out;
    }
    std::size_t n = H5Tget_size(t);
    if (n == 0 || n > (std::size_t(1) << 30)) throw InputError(where(name), "a string of impossible size");
    std::string out(n, '\0');
    if (H5Dread(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, out.data()) < 0)
        throw InputError(where(name), "cannot read string");
    out.resize(std::strlen(out.c_str()));
    return out;
}

void H5File::write_float(const std::string& name, const float* data, const std::vector<std::size_t>& dims) {
    Handle s(make_space(dims), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), H5T_IEEE_F32LE, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_FLOAT, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_complex(const std::string& name, const std::complex<float>* data,
                           const std::vector<std::size_t>& dims) {
    Handle s(make_space(dims), H5Sclose);
    Handle ct(complex_type(), H5Tclose);
    Handle d(H5Dcreate2(id_, name.c_str(), ct, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    if (d < 0 || H5Dwrite(d, ct, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_double_scalar(const std::string& name, double v) {
    Handle s(H5Screate(H5S_SCALAR), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), H5T_IEEE_F64LE, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    if (d < 0 || H5Dwrite(d, H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_enum(const std::string& name, int value, const std::vector<std::pair<std::string, int>>& members) {
    Handle t(H5Tenum_create(H5T_NATIVE_INT32), H5Tclose);
    for (auto& m : members) {
        int32_t v = m.second;
        H5Tenum_insert(t, m.first.c_str(), &v);
    }
    hsize_t one = 1;
    Handle s(H5Screate_simple(1, &one, nullptr), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), t, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    int32_t v = value;
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_bool(const std::string& name, bool b) {
    Handle t(H5Tenum_create(H5T_NATIVE_INT8), H5Tclose);
    int8_t f = 0, tr = 1;
    H5Tenum_insert(t, "FALSE", &f);
    H5Tenum_insert(t, "TRUE", &tr);
    Handle s(H5Screate(H5S_SCALAR), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), t, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    int8_t v = b ? 1 : 0;
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &v) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

void H5File::write_string(const std::string& name, const std::string& str) {
    Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(t, H5T_VARIABLE);
    H5Tset_cset(t, H5T_CSET_UTF8);
    Handle s(H5Screate(H5S_SCALAR), H5Sclose);
    Handle d(H5Dcreate2(id_, name.c_str(), t, s, H5P_DEFAULT, UntimedDcpl(), H5P_DEFAULT), H5Dclose);
    const char* p = str.c_str();
    if (d < 0 || H5Dwrite(d, t, H5S_ALL, H5S_ALL, H5P_DEFAULT, &p) < 0)
        throw Error(where(name) + ": cannot write dataset");
}

}  // namespace nlos
