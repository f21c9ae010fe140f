#include "core/memory.h"

#include <malloc.h>

#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/error.h"

namespace nlos {

namespace {

// The value of `key` (in kB) in a /proc file, bytes; -1 if absent.
double read_proc_kb(const char* file, const char* key) {
    std::ifstream f(file);
    std::string line;
    std::string k = key;
    while (std::getline(f, line)) {
        if (line.compare(0, k.size(), k) == 0) {
            std::istringstream is(line.substr(k.size()));
            double v = 0;
            is >> v;
            return v * 1024.0;
        }
    }
    return -1;
}

// Large buffers (wavefronts, spectra, tiles, run buffers: megabytes each, made and freed block by
// block) are mapped apart and returned to the system when freed. glibc's default raises its mmap
// threshold to the size of each mapped block freed (up to 32 MiB), after which such buffers come
// from the heap, whose freed pieces stay resident: a 4-block RSD run at 256^2 then held 414 MiB
// where its buffers need 230. A fixed threshold keeps that from happening.
const int kLargeAllocationsMapped = mallopt(M_MMAP_THRESHOLD, 4 << 20);

}  // namespace

int large_allocations_mapped() { return kLargeAllocationsMapped; }

double available_memory_bytes() {
    double v = read_proc_kb("/proc/meminfo", "MemAvailable:");
    return v > 0 ? v : 1e15;
}

double peak_memory_bytes() {
    double v = read_proc_kb("/proc/self/status", "VmHWM:");
    return v > 0 ? v : 0;
}

double resident_memory_bytes() {
    double v = read_proc_kb("/proc/self/status", "VmRSS:");
    return v > 0 ? v : 0;
}

bool reset_peak_memory() {
    std::ofstream f("/proc/self/clear_refs");
    f << "5";
    f.flush();
    return static_cast<bool>(f);
}

void check_fits_in_memory(double bytes, const std::string& where, const std::string& what) {
    double avail = available_memory_bytes();
    if (!(bytes <= kMemorySafety * avail)) {
        char buf[256];
        std::snprintf(buf, sizeof buf, "%s needs %.2f GiB but only %.2f GiB of memory is available", what.c_str(),
                      bytes / (1024.0 * 1024 * 1024), avail / (1024.0 * 1024 * 1024));
        throw InputError(where, buf);
    }
}

}  // namespace nlos
