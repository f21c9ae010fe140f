// The benchmarks' exit codes, as the nlos command's: body()'s own code, 2 for bad input
// (InputError), 1 for any other failure, each failure printed on stderr as "<prefix>: <message>".
#pragma once
#include <cstdio>
#include <exception>

#include "core/error.h"

namespace nlos {

template <class Body>
int bench_main(const char* prefix, Body&& body) {
    try {
        return body();
    } catch (const InputError& e) {
        std::fprintf(stderr, "%s: %s\n", prefix, e.what());
        return 2;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "%s: %s\n", prefix, e.what());
        return 1;
    }
}

}  // namespace nlos
