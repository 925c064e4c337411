// wingman/util/process.h: run a child process with a deadline, and write files atomically.
//
// Used by the CLI (graphviz `dot`, the launcher) and by the tests, which start the real
// executables. Every child is reaped; a child that outlives its deadline is killed (SIGKILL).
#pragma once

#include <chrono>
#include <string>
#include <vector>

namespace wingman::util {

struct ProcessResult {
  int exit_code = -1;      ///< exit status, or -1 when the child died of a signal
  int term_signal = 0;     ///< the signal that ended it, or 0
  bool timed_out = false;  ///< killed by us at the deadline
  std::string out;         ///< everything it wrote to stdout
  std::string err;         ///< everything it wrote to stderr
};

/// Runs argv[0] (looked up on PATH) with `input` on its stdin, collecting stdout and stderr,
/// for at most `timeout`. Throws std::runtime_error when the program cannot be started (the
/// message names it and the cause, e.g. "cannot run 'dot': No such file or directory").
ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input,
                          std::chrono::milliseconds timeout);

/// Starts argv[0] (a path, or looked up on PATH) in the background with stdin from /dev/null and
/// stdout and stderr appended to `log_path` (empty: inherited). Returns its pid; the caller
/// reaps it. Throws std::runtime_error naming the program and the cause when it cannot start.
int spawn(const std::vector<std::string>& argv, const std::string& log_path);

/// Makes the programs this process starts from now on back their malloc heaps with transparent
/// huge pages: adds glibc.malloc.hugetlb=1 to GLIBC_TUNABLES in our environment (tunables are
/// read when a program starts; a hugetlb setting the user made is kept). `wingman run` calls it
/// for its monitor, fork server and agents: their DDS buffers then take fewer page faults, each
/// of which costs a guest VM dearly (docs/performance.md#page-faults). Call it before any thread
/// exists (setenv).
void huge_pages_for_children();

/// Puts the calling thread in the SCHED_RR class at `priority` (1..99). The threads it creates
/// from then on and the programs it starts inherit the class (fork and exec keep it). Returns
/// an empty string, or why the kernel refused ("Operation not permitted": it takes root,
/// CAP_SYS_NICE or an RLIMIT_RTPRIO of at least `priority`, `ulimit -r`).
std::string set_round_robin(int priority);

/// Text for a waitpid() status: "exited with code 2", "killed by signal 9 (Killed)".
std::string describe_exit(int status);

/// Writes `content` to `path` through a temporary file in the same directory and a rename, so a
/// reader never sees a partial file and a failure leaves any old file untouched. Throws
/// std::runtime_error naming the path and the cause.
void write_file_atomic(const std::string& path, const std::string& content);

}  // namespace wingman::util
