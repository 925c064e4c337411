// Command-line options shared by wingman-agent and wingman-monitor (and built by the launcher).
#pragma once

#include <CLI/CLI.hpp>
#include <chrono>
#include <string>
#include <vector>

#include "wingman/agents/dds.h"

namespace wingman::agents {

struct AgentOptions {
  std::string scenario;
  std::string uav;          ///< agent only
  std::string out;          ///< monitor only: output folder
  DdsOptions dds;
  Clock clock = Clock::kLockstep;
  double rate = 1.0;        ///< realtime: sim seconds per wall second
  double publish_rate = 100;  ///< realtime: messages per wall second of each agent [Hz]
  /// realtime: playout delay of leader samples [ms of wall time]; < 0: four publish periods
  double playout_ms = -1;
  std::size_t batch = 0;    ///< lockstep: steps per message; 0: SampleCodec::max_batch
  std::chrono::seconds stall_timeout{30};   ///< no progress for this long: fail
  std::chrono::seconds start_timeout{120};  ///< not all ready / started within this: fail
  std::string log_level;    ///< spdlog level; empty: SPDLOG_LEVEL or info
  bool plain = false;       ///< monitor: line-per-interval output even on a terminal
  std::string http;         ///< monitor: "[ADDR:]PORT" to serve the dashboard on; empty: off
  bool http_keep = false;   ///< monitor: keep serving after the run until interrupted
};

/// --scenario, --domain, --run, --clock, --rate, --batch, --transport, --discovery, --hosts,
/// --discovery-server, --participant-id, --stall-timeout,
/// --start-timeout, --log-level (and --uav for the agent, --out/--plain for the monitor).
void add_common_options(CLI::App& app, AgentOptions& o);
void add_agent_options(CLI::App& app, AgentOptions& o);
void add_monitor_options(CLI::App& app, AgentOptions& o);
/// --http [ADDR:]PORT and --http-keep (the monitor's, and passed through by the launchers).
void add_http_options(CLI::App& app, AgentOptions& o);
/// The arguments of add_http_options that reproduce `o` (empty when --http is off).
std::vector<std::string> http_args(const AgentOptions& o);

/// Resolves defaults after parsing: the run id defaults to the scenario file's stem, so that
/// agents and a monitor started by hand without --run agree. Throws std::invalid_argument.
void finish_options(AgentOptions& o);

/// The command-line arguments of add_common_options that reproduce `o` (the same for every
/// participant of a run), with `scenario` as --scenario: what the launcher and `wingman
/// compose` pass to every agent and the monitor.
std::vector<std::string> common_args(const AgentOptions& o, const std::string& scenario);

/// spdlog to stderr, "[time] [name] [level] message"; level from `level`, else SPDLOG_LEVEL.
void setup_logging(const std::string& name, const std::string& level);

}  // namespace wingman::agents
