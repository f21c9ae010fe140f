// Subcommand registry of the `nlos` executable: each apps/cmd_*.cpp defines one static
// Registration that adds its CLI11 subcommand and returns the function that runs it.
#pragma once
#include <functional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace nlos::app {

// setup(app) adds options to the subcommand and returns the action to run (exit code).
using Setup = std::function<std::function<int()>(CLI::App&)>;

struct Registration {
    Registration(std::string name, std::string description, Setup setup);
};

struct CommandEntry {
    std::string name, description;
    Setup setup;
};
std::vector<CommandEntry>& commands();

}  // namespace nlos::app
