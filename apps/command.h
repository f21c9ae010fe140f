// The subcommands of the `nlos` executable: one table (commands(), main.cpp) of entries, each
// defined by its apps/cmd_<name>.cpp (core/registry.h describes the shape every table shares).
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "core/registry.h"

namespace nlos::app {

// setup(sub) adds the subcommand's options (its parameters) to `sub` and returns the action to
// run once they are parsed: the exit code (main turns an InputError into exit code 2 and any
// other exception into 1).
using Setup = std::function<std::function<int()>(CLI::App&)>;

struct Command {
    std::string name, description;
    Setup setup;
};

// Every subcommand, by name (the order of `nlos --help`).
const Registry<Command>& commands();

// The entries, one per apps/cmd_<name>.cpp.
Command analyze_command();
Command convert_command();
Command dataset_command();
Command info_command();
Command recon_command();
Command render_command();
Command scene_command();

}  // namespace nlos::app
