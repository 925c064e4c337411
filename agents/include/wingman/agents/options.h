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
  /// --rt-priority: -1 auto (SCHED_RR at kDefaultRtPriority when permitted, normal scheduling
  /// otherwise), 0 off (normal scheduling), 1..99 SCHED_RR at that priority or fail
  int rt_priority = -1;
};

/// The SCHED_RR priority of --rt-priority auto: low among realtime tasks (the kernel's
/// threaded interrupts run at 50), above every normal one.
inline constexpr int kDefaultRtPriority = 10;

/// --rt-priority auto|off|1..99 into `target` (-1, 0, N); the agent's, the monitor's and the
/// launcher's.
void add_rt_priority_option(CLI::App& app, int& target);

/// What apply_rt_priority did.
struct Scheduling {
  std::string text;     ///< for the log: "SCHED_RR priority 10", "normal (...)"
  std::string refused;  ///< auto, refused: "SCHED_RR priority 10 refused: <why> (it takes ...)"
};

/// Applies --rt-priority to the calling thread. The threads it creates afterwards (a
/// participant's) and the processes it starts inherit it, so call it before either. Why:
/// agents and the monitor wake for every message and every realtime period; in the normal class
/// a wake-up waits for the CPU's current task's slice, in SCHED_RR it preempts it. On the 2-core
/// machine the 100-UAV realtime p99 lag went from 8.6 - 13.2 ms to 1.1 - 3.7 ms, and lockstep
/// runs took 20 - 30 % less wall time and CPU (BENCHMARKS.md, "Round-robin scheduling"). Auto
/// falls back on normal scheduling when the kernel refuses (not root, no CAP_SYS_NICE, `ulimit
/// -r` too low); throws std::invalid_argument naming --rt-priority when an explicit priority is
/// refused.
Scheduling apply_rt_priority(int rt_priority);

/// --scenario, --domain, --run, --clock, --rate, --batch, --transport, --discovery, --hosts,
/// --discovery-server, --participant-id, --stall-timeout,
/// --start-timeout, --log-level, --rt-priority (and --uav for the agent, --out/--plain for the monitor).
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
