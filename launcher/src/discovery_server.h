// `--discovery-server auto`: the run's own Fast DDS Discovery Server.
#pragma once

#include <sys/resource.h>

#include <filesystem>
#include <string>

namespace wingman::launcher {

/// `--discovery-server auto`: a Fast DDS Discovery Server of the run's own (fast-discovery-server,
/// the program `fastdds discovery` runs) on 127.0.0.1 and a free UDP port, started before the
/// agents and stopped after them.
class LocalDiscoveryServer {
 public:
  /// Starts it and waits until it reports ready (at most 10 s). Throws std::runtime_error
  /// naming the log when it exits or stays silent.
  explicit LocalDiscoveryServer(const std::filesystem::path& log);
  ~LocalDiscoveryServer() { stop(); }
  LocalDiscoveryServer(const LocalDiscoveryServer&) = delete;
  LocalDiscoveryServer& operator=(const LocalDiscoveryServer&) = delete;
  const std::string& address() const { return address_; }
  int pid() const { return pid_; }
  /// The launcher's wait loop reaped it (it died during the run), with what wait4 said.
  void reaped(int status, const rusage& usage) {
    pid_ = -1;
    status_ = status;
    usage_ = usage;
  }
  /// SIGTERM, up to 3 s, then SIGKILL; always reaped.
  void stop();
  /// Once it has been reaped: its wait status and its resource use (wait4), for
  /// OUT/processes.csv.
  int status() const { return status_; }
  const rusage& usage() const { return usage_; }

 private:
  std::filesystem::path log_;
  std::string address_;
  int pid_ = -1;
  int status_ = 0;
  rusage usage_{};
};

}  // namespace wingman::launcher
