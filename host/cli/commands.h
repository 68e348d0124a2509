// commands.h: the mltedit subcommands, one file each (host/cli/*.cpp). Each registers its options
// on the CLI11 app and returns the callback that runs it; main.cpp maps exceptions to messages.
#pragma once

#include <CLI/CLI.hpp>

#include <functional>

namespace mltedit::cli {

using Command = std::function<int()>;

Command add_devices_command(CLI::App& app);
Command add_render_command(CLI::App& app);
Command add_diff_command(CLI::App& app);
Command add_rerender_command(CLI::App& app);
Command add_session_command(CLI::App& app);

} // namespace mltedit::cli
