// wingman/runtime/options.h: the options of the processes of a run, free of any command-line
// library (cli/options.h binds them to CLI11 for the three mains).
#pragma once

#include <algorithm>
#include <chrono>
#include <cstddef>
#include <string>
#include <vector>

#include "wingman/transport/discovery.h"
#include "wingman/transport/participant.h"

namespace wingman::runtime {

using transport::Clock;

/// What every participant of a run shares: the launcher and `wingman compose` pass the same to
/// every agent and the monitor (common_args).
struct RunOptions {
  std::string scenario;     ///< scenario file (YAML)
  transport::DdsOptions dds;
  Clock clock = Clock::kLockstep;
  double rate = 1.0;          ///< realtime: sim seconds per wall second
  double publish_rate = 100;  ///< realtime: messages per wall second of each agent [Hz]
  /// realtime: playout delay of leader samples [ms of wall time]; < 0: four publish periods
  double playout_ms = -1;
  std::size_t batch = 0;    ///< lockstep: steps per message; 0: SampleCodec::max_batch
  std::chrono::seconds stall_timeout{30};   ///< no progress for this long: fail
  std::chrono::seconds start_timeout{120};  ///< not all ready / started within this: fail
  bool start_timeout_given = false;  ///< --start-timeout was given (else default_start_timeout)
  std::string log_level;    ///< spdlog level; empty: SPDLOG_LEVEL or info
  /// --rt-priority: -1 auto (SCHED_RR at kDefaultRtPriority when permitted, normal scheduling
  /// otherwise), 0 off (normal scheduling), 1..99 SCHED_RR at that priority or fail
  int rt_priority = -1;
};

/// One agent: the run's options and the UAV it flies.
struct AgentOptions : RunOptions {
  std::string uav;  ///< a topology node
};

/// The monitor (and what the launchers pass on to it).
struct MonitorOptions : RunOptions {
  std::string out;         ///< output folder; empty: out/<scenario stem>
  bool plain = false;      ///< line-per-interval output even on a terminal
  std::string http;        ///< "[ADDR:]PORT" to serve the dashboard on; empty: off
  bool http_keep = false;  ///< keep serving after the run until interrupted
  /// --http-control: the dashboard may re-parent followers (realtime), with a token printed at
  /// start (docs/browser.md#live-re-parenting); off: the port is read-only
  bool http_control = false;
  /// --write-events FILE: the run's operator events as an events file for `wingman sim
  /// --events` (empty: not written)
  std::string write_events;
  /// --attach RUN: join the running formation of run RUN read-only (docs/distributed.md#attach):
  /// no START, STOP, status or credits; best-effort readers, so that it never holds a writer
  /// back; records only with --out, from the step it joined
  bool attach = false;
  /// --take-over (with --attach, realtime; what `wingman run` starts when its monitor dies): the
  /// run's own monitor again: reliable readers, the records in --out continued after a marked
  /// gap, the run's control (its GUID prefix is one the agents obey)
  bool take_over = false;
};

/// Resolves defaults after parsing: the run id defaults to the scenario file's stem, so that
/// agents and a monitor started by hand without --run agree; checks what options cannot be
/// combined. Throws std::invalid_argument naming the option.
void finish_options(RunOptions& o);

/// The start timeout `wingman run` gives a formation of `uavs` UAVs without --start-timeout:
/// 120 s, or 1 s per UAV when that is longer (above 120 UAVs). The launcher starts its agents
/// one at a time, so a large formation's start grows with N: on 2 cores 500 UAVs took 89 - 174 s
/// with other work on them and once 222 s to the first step on a quiet machine
/// (docs/performance.md#500-uavs-on-one-host); a timeout only bounds how long a failed start
/// takes to be reported, so it leaves room.
inline std::chrono::seconds default_start_timeout(std::size_t uavs) {
  return std::max(std::chrono::seconds(120), std::chrono::seconds(uavs));
}

/// The command-line arguments that reproduce `o` (the same for every participant of a run), with
/// `scenario` as --scenario: what the launcher and `wingman compose` pass to every agent and the
/// monitor.
std::vector<std::string> common_args(const RunOptions& o, const std::string& scenario);
/// The monitor's --http, --http-keep, --http-control and --write-events arguments that
/// reproduce `o` (empty when none is given).
std::vector<std::string> http_args(const MonitorOptions& o);

}  // namespace wingman::runtime
