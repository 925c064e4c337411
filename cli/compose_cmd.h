// `wingman compose`: a Docker Compose / podman-compose file for a formation, one container per UAV
// plus the monitor.
#pragma once

#include <CLI/CLI.hpp>

namespace wingman::cli {

void add_compose_command(CLI::App& app, int& exit_code);

}  // namespace wingman::cli
