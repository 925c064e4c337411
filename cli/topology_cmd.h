// `wingman topology ...` subcommands.
#pragma once

#include <CLI/CLI.hpp>

namespace wingman::cli {

/// Adds `topology check|show|render|generate` to `app`; the chosen one runs from the callback
/// and stores its exit code in `exit_code`.
void add_topology_commands(CLI::App& app, int& exit_code);

}  // namespace wingman::cli
