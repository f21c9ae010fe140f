// nlos: render, reconstruct and analyse non-line-of-sight captures.
// Exit codes: 0 success, 2 bad input (file, key, argument), 1 internal failure.
#include <cstdio>
#include <exception>
#include <map>

#include "apps/command.h"
#include "core/atomic_file.h"
#include "core/error.h"

namespace nlos::app {

const Registry<Command>& commands() {
    static const Registry<Command> table({analyze_command(), convert_command(), dataset_command(), info_command(),
                                          recon_command(), render_command(), scene_command()});
    return table;
}

}  // namespace nlos::app

int main(int argc, char** argv) {
    using namespace nlos::app;
    // Ctrl-C / kill: remove the temporary outputs of this run before the process ends (exit status
    // 128 + signal), so an interrupted command never leaves a partial file.
    nlos::install_signal_cleanup();
    CLI::App app{"nlos: transient rendering, reconstruction and analysis for non-line-of-sight imaging"};
    app.require_subcommand(1);
    app.set_version_flag("--version", std::string(NLOS_VERSION));
    std::map<CLI::App*, std::function<int()>> actions;
    for (auto& c : commands()) {
        CLI::App* sub = app.add_subcommand(c.name, c.description);
        actions[sub] = c.setup(*sub);
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) { return app.exit(e); } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) { return app.exit(e); } catch (const CLI::ParseError& e) {
        // One line, like every other error; `--help` shows the usage.
        std::fprintf(stderr, "error: %s (see --help)\n", e.what());
        return 2;
    }
    try {
        for (auto& [sub, act] : actions)
            if (sub->parsed()) return act();
    } catch (const nlos::InputError& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 2;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "error: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "error: %s\n", e.what());
        return 1;
    }
    return 1;
}
