// `wingman check|sim|compare|design` subcommands (scenarios, the in-process simulator).
#pragma once

#include <CLI/CLI.hpp>

namespace wingman::cli {

void add_sim_commands(CLI::App& app, int& exit_code);

}  // namespace wingman::cli
