// `wingman security init`: a DDS-Security folder for a formation, generated from its topology.
#pragma once

#include <CLI/CLI.hpp>

namespace wingman::cli {

void add_security_command(CLI::App& app, int& exit_code);

}  // namespace wingman::cli
