// This process's memory: what the machine has available (/proc/meminfo), this process's peak
// resident set (/proc/self/status), and the check made before a large allocation.
#pragma once
#include <string>

namespace nlos {

// MemAvailable from /proc/meminfo, bytes (1e15 if unknown).
double available_memory_bytes();
// 1 when the allocator maps blocks of 4 MiB and more apart (set as the library loads: freed large
// buffers return to the system rather than staying in the heap).
int large_allocations_mapped();
// Peak resident set size of this process so far, bytes (VmHWM; 0 if unknown).
double peak_memory_bytes();
// This process's resident set now, bytes (VmRSS; 0 if unknown).
double resident_memory_bytes();
// Sets the peak back to the resident set now (/proc/self/clear_refs); false where unsupported.
bool reset_peak_memory();
// The share of the available memory a plan may use (the rest for what estimates do not see).
constexpr double kMemorySafety = 0.9;
// Throws InputError naming `where` unless `bytes` fit in kMemorySafety of the available memory; the message
// says "<what> needs X GiB but only Y GiB of memory is available".
void check_fits_in_memory(double bytes, const std::string& where, const std::string& what);

}  // namespace nlos
