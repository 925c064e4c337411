// Internal to wingman_util: what spawn, run_process and ForkServer share (fork + exec, log files,
// errno text).
#pragma once

#include <sys/types.h>

#include <string>
#include <vector>

namespace wingman::util::detail {

/// Forks and execs argv[0] (looked up on PATH) with fd 0/1/2 of the child taken from
/// `child_fds` (-1: /dev/null for stdin, inherited for stdout and stderr). Waits until the exec
/// either happened or failed; on failure reaps the child and throws std::runtime_error naming the
/// program. The caller keeps ownership of child_fds. `extra_env` ("NAME=value") is added to the
/// child's environment.
pid_t fork_exec(const std::vector<std::string>& argv, const int (&child_fds)[3],
                const std::vector<std::string>& extra_env = {});

/// Opens (creates) `path` for appending, close-on-exec; the caller closes it. Throws
/// std::runtime_error "cannot write 'PATH': cause".
int open_log(const std::string& path);

/// strerror(e) as a string.
std::string errno_text(int e);

}  // namespace wingman::util::detail
