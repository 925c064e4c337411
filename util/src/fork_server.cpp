#include "wingman/util/fork_server.h"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <deque>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <stdexcept>

#include "fork_exec.h"

namespace wingman::util {
namespace {

using detail::errno_text;

/// Reads exactly n bytes. False on EOF before the first byte (and on any error); a message cut
/// short is an error too.
bool read_full(int fd, void* p, std::size_t n) {
  auto* b = static_cast<char*>(p);
  std::size_t got = 0;
  while (got < n) {
    const ssize_t r = ::read(fd, b + got, n - got);
    if (r < 0 && errno == EINTR) continue;
    if (r <= 0) return false;
    got += static_cast<std::size_t>(r);
  }
  return true;
}

/// Writes exactly n bytes on a socket, without SIGPIPE when the peer is gone. False on error.
bool send_full(int fd, const void* p, std::size_t n) {
  const auto* b = static_cast<const char*>(p);
  std::size_t done = 0;
  while (done < n) {
    const ssize_t w = ::send(fd, b + done, n - done, MSG_NOSIGNAL);
    if (w < 0 && errno == EINTR) continue;
    if (w <= 0) return false;
    done += static_cast<std::size_t>(w);
  }
  return true;
}

constexpr std::uint32_t kMaxStrings = 4096, kMaxString = 1 << 20;
/// How long the server waits for a child's report_started before it forks the next anyway [ms].
constexpr int kStartWaitMs = 10000;
/// In a child: where report_started writes (-1: not a fork server's child, or reported).
int g_started_fd = -1;

/// One request (log path, argv...); false at EOF or on a malformed one.
bool read_request(int fd, std::vector<std::string>& out) {
  std::uint32_t n = 0;
  if (!read_full(fd, &n, sizeof n) || n < 2 || n > kMaxStrings) return false;
  out.assign(n, {});
  for (auto& s : out) {
    std::uint32_t len = 0;
    if (!read_full(fd, &len, sizeof len) || len > kMaxString) return false;
    s.resize(len);
    if (len > 0 && !read_full(fd, s.data(), len)) return false;
  }
  return true;
}

/// Threads of this process (from /proc/self/status); 0 when unknown.
int thread_count() {
  std::ifstream in("/proc/self/status");
  for (std::string line; std::getline(in, line);)
    if (line.rfind("Threads:", 0) == 0) return std::atoi(line.c_str() + 8);
  return 0;
}

/// In the forked child: its files, signals and command line; then it tells the server its pid
/// on `started` (or -errno) and runs the program's entry.
[[noreturn]] void become_child(const std::vector<std::string>& req, char* area, std::size_t space,
                               int started, const std::function<int(int, char**)>& entry) {
  const int log = ::open(req[0].c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  const int in = ::open("/dev/null", O_RDONLY | O_CLOEXEC);
  if (log < 0 || in < 0) {
    const std::int32_t r = -errno;
    std::fprintf(stderr, "fork server: cannot open '%s': %s\n", req[0].c_str(), std::strerror(errno));
    (void)send_full(started, &r, sizeof r);
    ::_exit(127);
  }
  ::dup2(in, 0);
  ::dup2(log, 1);
  ::dup2(log, 2);
  ::close(in);
  ::close(log);
  // Nothing else of the server's (the sockets of a sibling still starting) stays open in us.
  if (started > 3) ::close_range(3, static_cast<unsigned>(started) - 1, 0);
  ::close_range(static_cast<unsigned>(started) + 1, ~0U, 0);
  // What exec would have reset: every handler back to its default, nothing blocked.
  for (int sig = 1; sig < NSIG; ++sig)
    if (sig != SIGKILL && sig != SIGSTOP) ::signal(sig, SIG_DFL);
  sigset_t none;
  sigemptyset(&none);
  ::sigprocmask(SIG_SETMASK, &none, nullptr);
  // /proc/PID/cmdline: our argv, NUL-separated, the rest of the server's space zeroed (the
  // kernel shows the whole range when its last byte is NUL).
  std::memset(area, 0, space);
  std::size_t at = 0;
  for (std::size_t i = 1; i < req.size() && at + 1 < space; ++i) {
    const std::size_t n = std::min(req[i].size(), space - 1 - at);
    std::memcpy(area + at, req[i].data(), n);
    at += n + 1;
  }
  // Only now is it the process a caller looks for (by pid, by command line); report_started
  // says when its start-up is done.
  const std::int32_t pid = ::getpid();
  (void)send_full(started, &pid, sizeof pid);
  g_started_fd = started;
  std::vector<std::string> args(req.begin() + 1, req.end());
  std::vector<char*> argv;
  for (auto& a : args) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::exit(entry(static_cast<int>(args.size()), argv.data()));
}

}  // namespace

void report_started() {
  if (g_started_fd < 0) return;
  const char up = 1;
  (void)send_full(g_started_fd, &up, 1);  // no SIGPIPE if the server is gone
  ::close(g_started_fd);
  g_started_fd = -1;
}

int serve_forks(int argc, char** argv, const std::function<int(int, char**)>& entry) {
  if (const int n = thread_count(); n != 1) {
    std::fprintf(stderr, "fork server: refusing to serve with %d threads (fork keeps one)\n", n);
    return 2;
  }
  // The bytes of our argv (contiguous, as the kernel laid them out): our children's cmdline.
  char* area = argv[0];
  const std::size_t space =
      static_cast<std::size_t>(argv[argc - 1] + std::strlen(argv[argc - 1]) + 1 - argv[0]);
  ::unsetenv("LD_BIND_NOW");  // bound already (ForkServer); nothing our children start needs it
  ::signal(SIGPIPE, SIG_IGN);
  // Children still starting: their socket (report_started or EOF ends it) and deadline; the
  // next fork waits for the oldest while at_once are.
  struct Starting {
    int fd;
    std::chrono::steady_clock::time_point until;
  };
  std::deque<Starting> starting;
  const auto finish_oldest = [&starting] {
    const Starting s = starting.front();
    starting.pop_front();
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(s.until - std::chrono::steady_clock::now());
    pollfd pf{s.fd, POLLIN, 0};
    char up = 0;
    if (left.count() > 0 && ::poll(&pf, 1, static_cast<int>(left.count())) == 1) (void)!::read(s.fd, &up, 1);
    ::close(s.fd);
  };
  // One at a time: two at once (one per CPU) get small formations ready a little sooner and
  // large ones later (docs/performance.md#fork-server).
  constexpr std::size_t at_once = 1;
  std::vector<std::string> req;
  while (read_request(0, req)) {
    while (starting.size() >= at_once) finish_oldest();
    int p[2];  // a socket pair, not a pipe: writing to a server that is gone is no SIGPIPE
    std::int32_t reply = 0;
    if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, p) != 0) {
      reply = -errno;
    } else if (const pid_t mid = ::vfork(); mid == 0) {
      // The intermediate: forks the child and exits; the orphan goes to the client (a child
      // subreaper). The child says its pid once it is set up. A vfork: the intermediate
      // borrows our memory while we wait, so only the child's fork copies our page tables: one
      // copy per agent, not two, and the agents start one after another
      // (docs/performance.md#designs-once). It only forks, writes to a socket and
      // _exits (the child's side of fork runs in the child's own copy), and leaves our
      // descriptors alone: p[0] is closed by the child (become_child closes all but its own).
      const pid_t child = ::fork();
      if (child == 0) become_child(req, area, space, p[1], entry);
      if (child < 0) {
        const std::int32_t r = -errno;
        (void)send_full(p[1], &r, sizeof r);
      }
      ::_exit(0);
    } else {
      const int fork_errno = errno;
      ::close(p[1]);
      if (mid < 0) {
        reply = -fork_errno;
      } else {
        if (!read_full(p[0], &reply, sizeof reply)) reply = -EIO;  // it died before saying
        int st = 0;
        while (::waitpid(mid, &st, 0) < 0 && errno == EINTR) {
        }
      }
      if (reply > 0)  // it is starting: its report_started, its end, or the time limit ends that
        starting.push_back({p[0], std::chrono::steady_clock::now() + std::chrono::milliseconds(kStartWaitMs)});
      else
        ::close(p[0]);
    }
    if (!send_full(0, &reply, sizeof reply)) return 1;
  }
  while (!starting.empty()) finish_oldest();  // ends once its last children are up
  return 0;
}

ForkServer::ForkServer(std::vector<std::string> argv, const std::string& log_path) {
  if (argv.empty()) throw std::runtime_error("cannot run an empty command");
  program_ = argv[0];
  log_ = log_path;
  if (::prctl(PR_SET_CHILD_SUBREAPER, 1) != 0)
    throw std::runtime_error("cannot become a child subreaper: " + errno_text(errno));
  argv.insert(argv.begin() + 1, {"--fork-server", std::string(kArgvSpace, ' ')});
  const int log = detail::open_log(log_path);
  int sv[2];
  if (::socketpair(AF_UNIX, SOCK_STREAM | SOCK_CLOEXEC, 0, sv) != 0) {
    const int e = errno;
    ::close(log);
    throw std::runtime_error("cannot create a socket pair: " + errno_text(e));
  }
  try {
    // Every symbol bound at load (LD_BIND_NOW), once: the children inherit the bound tables
    // instead of each resolving, lazily, the same thousands of functions on first call.
    pid_ = detail::fork_exec(argv, {sv[1], log, log}, {"LD_BIND_NOW=1"});
  } catch (...) {
    ::close(sv[0]);
    ::close(sv[1]);
    ::close(log);
    throw;
  }
  ::close(sv[1]);
  ::close(log);
  fd_ = sv[0];
}

ForkServer::~ForkServer() { close(); }

void ForkServer::close() {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
}

int ForkServer::spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  if (argv.empty()) throw std::runtime_error("cannot run an empty command");
  if (fd_ < 0) throw std::runtime_error("the fork server of " + program_ + " is closed");
  ::close(detail::open_log(log_path));  // the same error as spawn() for a bad log, before anything starts
  std::string msg;
  const auto put = [&](const std::string& s) {
    const auto len = static_cast<std::uint32_t>(s.size());
    msg.append(reinterpret_cast<const char*>(&len), sizeof len);
    msg += s;
  };
  const auto n = static_cast<std::uint32_t>(argv.size() + 1);
  msg.append(reinterpret_cast<const char*>(&n), sizeof n);
  put(log_path);
  for (const auto& a : argv) put(a);
  std::int32_t reply = 0;
  bool ok = send_full(fd_, msg.data(), msg.size());
  if (ok) {  // a fork takes milliseconds; 30 s means the server is stuck
    // A signal (the caller's SIGCHLD of an agent that ended) ends a poll early: wait on.
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(30);
    pollfd p{fd_, POLLIN, 0};
    int ready = -1;
    for (;;) {
      const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(until - std::chrono::steady_clock::now());
      ready = ::poll(&p, 1, static_cast<int>(std::max<long long>(0, left.count())));
      if (ready >= 0 || errno != EINTR || left.count() <= 0) break;
    }
    ok = ready == 1 && read_full(fd_, &reply, sizeof reply);
  }
  if (!ok) throw std::runtime_error("the fork server of " + program_ + " (pid " + std::to_string(pid_) +
                                    ") is gone or does not answer (its log: " + log_ + ")");
  if (reply <= 0)
    throw std::runtime_error("cannot start " + argv[0] + " through its fork server: " + errno_text(-reply));
  return reply;
}

}  // namespace wingman::util
