// The HDF5 probe's memory (core/hdf5_file.h): a settled file that probed clean is not probed again
// until it changes; a file changed in place, even to the same size and mtime, is probed again.
#include <catch2/catch.hpp>

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <thread>

#include "core/capture_io.h"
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
