// wingman/util/fork_server.h: start many copies of one program without paying for exec each time.
//
// Why: an agent spends about half of the CPU it needs to become READY before its main() runs
// (exec, mapping its shared libraries, their symbol relocations, Fast DDS's static initialisers,
// the page faults of all that; docs/performance.md#fork-server). A fork server is one process of
// the program that has done all of that once and then forks a child per request; a child starts
// at main()'s work already linked and initialised (the pages are shared copy-on-write), runs the
// program's own entry with its own arguments and never returns to the server's loop. This is
// what Android's zygote and PostgreSQL's postmaster do.
//
// Each child is a child of the *client* (the process that started the server), not of the
// server: the client becomes a child subreaper (prctl PR_SET_CHILD_SUBREAPER), the server forks
// an intermediate process that forks the child and exits, and the orphaned child is reparented
// to the client before its pid is returned. So the client reaps its children, gets their exit
// status and rusage from wait4, and signals them by pid, exactly as with fork + exec.
//
// A child's /proc/PID/cmdline (what ps and pgrep -f show) is rewritten to the argv it runs
// with, in the space the server reserved for it in its own argv (kArgvSpace bytes); longer ones
// are cut. Its stdin is /dev/null, stdout and stderr are appended to its log file.
//
// Protocol (over the server's stdin, a Unix stream socket it also answers on): a request is a
// 32-bit count n and n strings (each a 32-bit length and its bytes): the log path, then argv
// (argv[0] first); the reply is a 32-bit pid (> 0), or -errno when the child could not be
// started. The server forks a request's child once no other child is starting (has not called
// report_started() yet, nor ended, for at most 10 s). EOF ends the server once its last child
// is up. Linux (prctl, /proc).
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace wingman::util {

/// Bytes of argv the server reserves for its children's command lines.
inline constexpr std::size_t kArgvSpace = 4096;

/// The client's side: starts the server, asks it for children.
class ForkServer {
 public:
  /// Starts `argv` (argv[0] a path; the program must call serve_forks when its first argument
  /// is "--fork-server", which this inserts, followed by the argv space, before argv[1] and
  /// what follows it) with stdout and stderr appended to
  /// `log_path`, and makes the calling process a child subreaper. Throws std::runtime_error
  /// naming the program when it cannot start.
  ForkServer(std::vector<std::string> argv, const std::string& log_path);
  /// Ends the server (closes its requests); does not wait for it (see pid()).
  ~ForkServer();
  ForkServer(const ForkServer&) = delete;
  ForkServer& operator=(const ForkServer&) = delete;

  /// Starts a child running the program with `argv` (argv[0] first), stdout and stderr appended
  /// to `log_path`. Returns its pid, a child of the calling process (reap it with waitpid or
  /// wait4). Throws std::runtime_error when the log cannot be opened or the server failed or
  /// is gone.
  int spawn(const std::vector<std::string>& argv, const std::string& log_path);
  /// Closes the request socket: the server exits once it has answered every request and its
  /// last child is up.
  void close();
  /// The server's pid: a child of the calling process, which reaps it (after close()).
  int pid() const { return pid_; }

 private:
  int pid_ = -1;
  int fd_ = -1;  ///< our end of the socket (requests out, replies in)
  std::string program_, log_;
};

/// In a child of a fork server: says that its start-up is done (for an agent: its DDS entities
/// exist). The server has one child starting at a time and forks the next once it has said so
/// (or ended, or after 10 s), so that each has done its costly part before the next begins:
/// started all at once, a large formation's agents take each other's CPU and swamp discovery
/// (docs/performance.md#fork-server). Exec'd agents are paced only by their own exec. No-op in
/// any other process, and after the first call.
void report_started();

/// The server's side: call from main() when argv[1] is "--fork-server". Serves requests until
/// EOF on stdin, then returns 0 (in the server). In each child it calls `entry(argc, argv)`
/// with the requested argv and exits with what it returns (std::exit, so static destructors
/// run as after main). Refuses (returns 2, with a message on stderr) when the process has more
/// than one thread: fork keeps only the calling thread.
int serve_forks(int argc, char** argv, const std::function<int(int, char**)>& entry);

}  // namespace wingman::util
