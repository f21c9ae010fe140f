#include "core/format.h"

#include <cstdio>

namespace nlos {

std::string format_seconds(double s) {
    char b[32];
    if (s < 1)
        std::snprintf(b, sizeof b, "%.0f ms", s * 1e3);
    else if (s < 120)
        std::snprintf(b, sizeof b, "%.2f s", s);
    else
        std::snprintf(b, sizeof b, "%.1f min", s / 60);
    return b;
}

std::string format_bytes(double x) {
    char b[32];
    if (x >= 1024.0 * 1024 * 1024)
        std::snprintf(b, sizeof b, "%.2f GiB", x / (1024.0 * 1024 * 1024));
    else
        std::snprintf(b, sizeof b, "%.1f MiB", x / (1024.0 * 1024));
    return b;
}

}  // namespace nlos
