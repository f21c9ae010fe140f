// nlos-h5probe: the process in which the library first opens an HDF5 file it is about to read
// (core/hdf5_probe_process.cpp), so that libhdf5 crashing or looping on damaged metadata ends this process
// instead of the reader. Started once per reading process and kept: a fork of the reader per file
// cost the reader a copy-on-write fault on every page it wrote afterwards, and a Python reader's
// read of an 8.7 MiB capture took 143 ms that way against 21.8 ms with this helper on the 2-core VM
// (python/bench/hdf5_probe.py, docs/python.md).
//
// Protocol, on the socket that is its stdin and stdout: the reader sends a path (a 32-bit length in
// the machine's byte order, then the bytes); the probe walks the file (core/hdf5_probe.h) and
// answers one byte: 'k' if libhdf5 reported no error on the way, 'e' if it did. After an 'e' it
// exits, so that whatever state libhdf5 kept from a file it had trouble with never meets the next
// one. It exits at the end of its input (the reader closed it, or ended). A crash, or an abnormal
// exit (AddressSanitizer's), answers nothing: the reader sees the socket close.
#include <malloc.h>
#include <unistd.h>

#include <cstdint>
#include <string>

#include "core/hdf5_probe.h"

namespace {

bool read_all(int fd, void* p, std::size_t n) {
    auto* c = static_cast<char*>(p);
    while (n > 0) {
        ssize_t r = ::read(fd, c, n);
        if (r <= 0) return false;  // end of input, or an error: both end the probe
        c += r;
        n -= static_cast<std::size_t>(r);
    }
    return true;
}

herr_t note_error(hid_t, void* failed) {  // libhdf5's automatic error report: count, print nothing
    *static_cast<bool*>(failed) = true;
    return 0;
}

}  // namespace

int main() {
    // Memory freed after one file is kept for the next: trimmed or unmapped, it would be faulted
    // in again by every probe (3.7 ms a probe of the stock 64 x 64 capture instead of 0.9 ms on the
    // 2-core VM, where a page fault costs 10-30 us). What is kept is bounded by the largest file's
    // walk (datasets up to 4 MiB and libhdf5's caches).
    mallopt(M_MMAP_THRESHOLD, 32 << 20);
    mallopt(M_TRIM_THRESHOLD, 256 << 20);
    bool failed = false;
    H5Eset_auto2(H5E_DEFAULT, note_error, &failed);
    for (;;) {
        std::uint32_t n = 0;
        if (!read_all(0, &n, sizeof n) || n == 0 || n > (1u << 20)) ::_exit(0);
        std::string path(n, '\0');
        if (!read_all(0, path.data(), n)) ::_exit(0);
        failed = false;
        nlos::detail::hdf5_probe_walk(path.c_str());
        const char answer = failed ? 'e' : 'k';
        if (::write(1, &answer, 1) != 1 || failed) ::_exit(0);
    }
}
