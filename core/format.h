// Durations and sizes as text for messages and reports.
#pragma once
#include <string>

namespace nlos {

// "12.3 s" / "850 ms"; "1.25 GiB" / "512 MiB"
std::string format_seconds(double s);
std::string format_bytes(double b);

}  // namespace nlos
