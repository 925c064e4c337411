// Internal to wingman_util: the fork + exec that spawn, run_process and ForkServer share.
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

}  // namespace wingman::util::detail
