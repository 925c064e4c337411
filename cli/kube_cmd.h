// `wingman kube`: Kubernetes manifests for a formation (one pod per UAV, the monitor, a Fast DDS
// Discovery Server or per-UAV Services for static discovery), also playable by `podman kube play`.
#pragma once

#include <CLI/CLI.hpp>

namespace wingman::cli {

/// Adds the `kube` subcommand; its callback sets `exit_code` (0 written, 2 refused: nothing is
/// written then).
void add_kube_command(CLI::App& app, int& exit_code);

}  // namespace wingman::cli
