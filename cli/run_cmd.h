// `wingman run`: the launcher of a distributed formation.
#pragma once

#include <CLI/CLI.hpp>

namespace wingman::cli {

void add_run_command(CLI::App& app, int& exit_code);

}  // namespace wingman::cli
