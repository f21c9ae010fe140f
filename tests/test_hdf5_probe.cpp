// The HDF5 probe (core/hdf5_file.h): its memory (a settled file that probed clean is not probed
// again until it changes; a file changed in place, even to the same size and mtime, is probed
// again), and its process: one helper kept across reads, replaced after a file that killed it,
// started anew in a forked copy of the reader, and the fork fallback giving the same verdicts.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <thread>

#include "core/capture_io.h"
#include "core/error.h"
#include "core/hdf5_file.h"
#include "core/units.h"
#include "test_files.h"

using namespace nlos;
namespace fs = std::filesystem;

namespace {

Capture tiny_capture() {
    Capture c;
    c.h_format = HFormat::T_Sx_Sy;
    c.shape = {16, 2, 2};
    c.H.assign(16 * 2 * 2, 0.5f);
    c.sensor_grid = WallGrid::regular({0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0, 0, 1}, 1.0, 1.0, 2, 2);
    c.laser_grid = c.sensor_grid;
    c.delta_t = ps_to_m(32);
    return c;
}

}  // namespace

TEST_CASE("the HDF5 probe runs once per settled file and again after any change", "[capture][hdf5]") {
    const fs::path dir = fs::temp_directory_path() / ("nlos_probe_" + std::to_string(::getpid()));
    fs::create_directories(dir);
    const std::string path = (dir / "c.h5").string();
    write_capture(path, tiny_capture());

    // Just written: its ctime is within the file clock's granularity of any change to come, so
    // it is probed at every read.
    std::size_t n0 = hdf5_probe_count();
    read_capture(path);
    read_capture(path);
    CHECK(hdf5_probe_count() == n0 + 2);

    // Settled (ctime over a second old): probed once, then remembered.
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    n0 = hdf5_probe_count();
    read_capture(path);
    read_capture(path);
    CHECK(hdf5_probe_count() == n0 + 1);

    // Rewritten in place with the same bytes, its mtime put back, and left to settle: size and
    // mtime are as before, only the ctime moved. It must be probed again.
    struct stat before;
    REQUIRE(::stat(path.c_str(), &before) == 0);
    const std::vector<char> bytes = test::slurp_bytes(path);
    {
        int fd = ::open(path.c_str(), O_WRONLY);
        REQUIRE(fd >= 0);
        REQUIRE(::write(fd, bytes.data(), bytes.size()) == static_cast<ssize_t>(bytes.size()));
        ::close(fd);
        timespec times[2] = {before.st_atim, before.st_mtim};
        REQUIRE(::utimensat(AT_FDCWD, path.c_str(), times, 0) == 0);
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1100));
    n0 = hdf5_probe_count();
    read_capture(path);
    CHECK(hdf5_probe_count() == n0 + 1);
    fs::remove_all(dir);
}

namespace {

// The message of reading `path` as a capture ("" if it reads).
std::string read_error(const std::string& path) {
    try {
        read_capture(path);
    } catch (const InputError& e) { return e.what(); }
    return "";
}

// Runs f() in a forked copy of this process and returns its exit status (f's return value), or -1.
template <class F>
int in_child(F f) {
    pid_t pid = ::fork();
    if (pid == 0) ::_exit(f());
    int st = 0;
    if (pid < 0 || ::waitpid(pid, &st, 0) != pid || !WIFEXITED(st)) return -1;
    return WEXITSTATUS(st);
}

const std::string kCrashes =
    std::string(NLOS_SOURCE_DIR) + "/tests/fuzz_regressions/tal_fourier_header_crashes_libhdf5.h5";

}  // namespace

TEST_CASE("one probe helper serves every read, and a file that kills it gets a new one", "[capture][hdf5]") {
    REQUIRE(std::getenv("NLOS_H5PROBE") == nullptr);  // the built helper, not an override
    const test::ScratchDir dir("probe_helper");
    const std::string a = dir / "a.h5", b = dir / "b.h5";
    write_capture(a, tiny_capture());
    write_capture(b, tiny_capture());
    read_capture(a);
    const long helper = hdf5_probe_helper_pid();
    REQUIRE(helper > 0);
    read_capture(b);
    CHECK(hdf5_probe_helper_pid() == helper);

    // libhdf5 segfaults in H5Dopen2 on this file: the probe dies of it, this process does not.
    const std::string e = read_error(kCrashes);
    // "crashed reading it (Segmentation fault)"; under AddressSanitizer "failed reading it (the
    // probe exited with 1)", its report of the overread.
    CHECK((e.find("damaged HDF5 metadata: libhdf5 crashed reading it") != std::string::npos ||
           e.find("damaged HDF5 metadata: libhdf5 failed reading it") != std::string::npos));
    CHECK(e.find(kCrashes) == 0);
    CHECK(hdf5_probe_helper_pid() == 0);
    read_capture(a);
    CHECK(hdf5_probe_helper_pid() > 0);
    CHECK(hdf5_probe_helper_pid() != helper);

    // A forked copy of this process does not share its helper's socket: it starts its own, and the
    // parent's goes on serving the parent.
    const long parent_helper = hdf5_probe_helper_pid();
    CHECK(in_child([&] {
              if (read_error(b) != "" || read_error(a) != "") return 1;
              const long h = hdf5_probe_helper_pid();
              return h > 0 && h != parent_helper ? 0 : 2;
          }) == 0);
    CHECK(read_error(b) == "");
    CHECK(hdf5_probe_helper_pid() == parent_helper);

    // Without the helper (NLOS_H5PROBE=fork), each file is probed in a fork of this process, with
    // the same verdicts.
    CHECK(in_child([&] {
              ::setenv("NLOS_H5PROBE", "fork", 1);
              const std::string f = read_error(kCrashes);
              if (f != e) return 1;
              if (read_error(a) != "") return 2;
              return hdf5_probe_helper_pid() == 0 ? 0 : 3;
          }) == 0);
}
