#include "processes.h"

#include <sys/wait.h>

#include <csignal>
#include <cstdio>

#include "wingman/runtime/process.h"
#include "wingman/util/process.h"

namespace wingman::launcher {
namespace fs = std::filesystem;

namespace {
double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

/// How a process ended: its wait status, except that SIGTERM is how the launcher stops the
/// run's Discovery Server once everyone has left (LocalDiscoveryServer::stop).
std::string exit_text(const Child& c) {
  if (c.name == "discovery-server" && WIFSIGNALED(c.status) && WTERMSIG(c.status) == SIGTERM)
    return "stopped at the end";
  return util::describe_exit(c.status);
}
}  // namespace

void write_processes_csv(const fs::path& path, const std::map<int, Child>& children,
                         const std::vector<int>& order) {
  std::string csv = "process,exit,user_s,sys_s,max_rss_kib,voluntary_switches,involuntary_switches\n";
  for (int pid : order) {
    const Child& c = children.at(pid);
    char row[256];
    std::snprintf(row, sizeof row, ",%s,%.3f,%.3f,%ld,%ld,%ld\n",
                  c.running ? "running" : exit_text(c).c_str(),
                  seconds(c.usage.ru_utime), seconds(c.usage.ru_stime), c.usage.ru_maxrss, c.usage.ru_nvcsw, c.usage.ru_nivcsw);
    csv += c.name + row;
  }
  util::write_file_atomic(path.string(), csv);
}

bool agent_ended_well(int status) {
  return WIFEXITED(status) && (WEXITSTATUS(status) == runtime::code(runtime::Exit::kOk) ||
                               WEXITSTATUS(status) == runtime::code(runtime::Exit::kStopped));
}

}  // namespace wingman::launcher
