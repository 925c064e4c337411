// The command-line options of wingman-agent, wingman-monitor and `wingman run` / `compose`,
// bound to CLI11: the one place that knows both the options (runtime/options.h) and CLI11.
#pragma once

#include <CLI/CLI.hpp>

#include "wingman/runtime/options.h"

namespace wingman::cli {

/// --rt-priority auto|off|1..99 into `target` (-1, 0, N).
void add_rt_priority_option(CLI::App& app, int& target);

/// --domain N, checked against 0..transport::kMaxDomain: the one spelling of the option for the
/// agent, the monitor, `wingman run`, `compose` and `kube`.
void add_domain_option(CLI::App& app, int& domain);

/// --scenario, --domain, --run, --clock, --rate, --publish-rate, --playout, --batch,
/// --transport, --discovery, --hosts, --id-base, --discovery-server, --security,
/// --participant-id, --stall-timeout, --start-timeout, --log-level, --rt-priority.
void add_run_options(CLI::App& app, runtime::RunOptions& o);
/// The run's options and --uav.
void add_agent_options(CLI::App& app, runtime::AgentOptions& o);
/// The run's options, --out, --plain, --http, --http-keep.
void add_monitor_options(CLI::App& app, runtime::MonitorOptions& o);
/// --http [ADDR:]PORT and --http-keep (the monitor's, and passed through by the launchers).
void add_http_options(CLI::App& app, runtime::MonitorOptions& o);

/// --http parses as [ADDR:]PORT and --http-keep comes with it. Throws std::invalid_argument
/// naming the option.
void check_http_options(const runtime::MonitorOptions& o);

/// runtime::finish_options and check_http_options. Throws
/// std::invalid_argument naming the option.
void finish_monitor_options(runtime::MonitorOptions& o);

}  // namespace wingman::cli
