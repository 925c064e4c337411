// The processes of a run as the launcher sees them, and what it writes of them.
#pragma once

#include <sys/resource.h>

#include <filesystem>
#include <map>
#include <string>
#include <vector>

namespace wingman::launcher {

struct Child {
  std::string name;  ///< UAV id, "monitor", "fork-server" or "discovery-server"
  std::string log;
  bool running = true;
  bool reported = false;  ///< its death was reported as a loss during the run
  int status = 0;
  rusage usage{};    ///< what wait4 reported when it was reaped
  bool uav = true;   ///< an agent (not the monitor, the fork server or the Discovery Server)
};

/// OUT/processes.csv: one row per process of the run (the run's own Discovery Server when it has
/// one, the fork server the agents were forked from, the monitor, then the agents in
/// topological order): its exit, CPU time [s] and peak
/// resident memory [KiB], and its context switches, voluntary (a thread slept: each wake-up) and
/// involuntary (preempted), from wait4. The fork server's row holds what starting them cost it
/// (its exec and linking once, two forks per agent); an agent's row what it cost from its fork.
void write_processes_csv(const std::filesystem::path& path, const std::map<int, Child>& children,
                         const std::vector<int>& order);

/// An agent's wait status that is no loss: its run completed (0), or it obeyed a STOP (3: the
/// monitor reports why).
bool agent_ended_well(int status);

}  // namespace wingman::launcher
