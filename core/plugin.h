// Plugins: the parts of the library that bring large shared-library chains (image writing through
// OpenImageIO, MPI) are built as small shared libraries that are opened on first use, so that a run
// that reads, reconstructs or renders loads neither (benchmarks/README.md, "Start-up").
#pragma once
#include <string>

namespace nlos {

// Opens the plugin `file` (e.g. "nlos-image.so") and returns the address of its entry point
// `symbol`. Looked for, in this order: at the path in the environment variable `env` if set (and
// only there); at `built_path` (where the build put it; may be empty); beside this process's
// executable; beside the shared object that holds this library (the Python module). Opened once per
// process and never closed. Error naming `what` (the work that needs it), the places looked at and
// the loader's message if it cannot be found or opened. global: its symbols are made available to
// the libraries opened after it (RTLD_GLOBAL), as Open MPI's components need.
void* plugin_symbol(const std::string& file, const char* env, const char* built_path, const char* symbol,
                    const std::string& what, bool global = false);

}  // namespace nlos
