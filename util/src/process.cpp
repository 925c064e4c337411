#include "wingman/util/process.h"

#include "fork_exec.h"

#include <fcntl.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>

namespace wingman::util {
namespace {

using detail::errno_text;

void close_fd(int& fd) {
  if (fd >= 0) ::close(fd);
  fd = -1;
}

}  // namespace

namespace detail {

std::string errno_text(int e) { return std::strerror(e); }

int open_log(const std::string& path) {
  const int fd = ::open(path.c_str(), O_WRONLY | O_CREAT | O_APPEND | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write '" + path + "': " + errno_text(errno));
  return fd;
}

pid_t fork_exec(const std::vector<std::string>& argv, const int (&child_fds)[3],
                const std::vector<std::string>& extra_env) {
  if (argv.empty()) throw std::runtime_error("cannot run an empty command");
  int exec_err[2];
  if (::pipe2(exec_err, O_CLOEXEC)) throw std::runtime_error("cannot create a pipe: " + errno_text(errno));
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  std::vector<char*> env;  // built before the fork: a forked child of threads may not allocate
  for (char** e = environ; *e; ++e) env.push_back(*e);
  for (const auto& e : extra_env) env.push_back(const_cast<char*>(e.c_str()));
  env.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) {
    const int e = errno;
    ::close(exec_err[0]);
    ::close(exec_err[1]);
    throw std::runtime_error("cannot fork: " + errno_text(e));
  }
  if (pid == 0) {
    const int in = child_fds[0] >= 0 ? child_fds[0] : ::open("/dev/null", O_RDONLY);
    if (in >= 0) ::dup2(in, 0);
    if (child_fds[1] >= 0) ::dup2(child_fds[1], 1);
    if (child_fds[2] >= 0) ::dup2(child_fds[2], 2);
    ::signal(SIGPIPE, SIG_DFL);
    // Nothing else of ours crosses the exec: without this, every agent held the launcher's DDS
    // sockets (its discovery ports stayed bound while any agent lived) and its other files.
    if (::close_range(3, ~0U, CLOSE_RANGE_CLOEXEC) != 0)
      for (int fd = 3; fd < 4096; ++fd) ::fcntl(fd, F_SETFD, FD_CLOEXEC);
    ::execvpe(args[0], args.data(), env.data());
    const int e = errno;
    (void)!::write(exec_err[1], &e, sizeof e);
    ::_exit(127);
  }
  ::close(exec_err[1]);
  int e = 0;
  const bool failed = ::read(exec_err[0], &e, sizeof e) == sizeof e;
  ::close(exec_err[0]);
  if (failed) {
    int st;
    ::waitpid(pid, &st, 0);
    throw std::runtime_error("cannot run '" + argv[0] + "': " + errno_text(e));
  }
  return pid;
}

}  // namespace detail

std::string set_round_robin(int priority) {
  sched_param p{};
  p.sched_priority = priority;
  if (::sched_setscheduler(0, SCHED_RR, &p) != 0) return errno_text(errno);
  return {};
}

using detail::fork_exec;

ProcessResult run_process(const std::vector<std::string>& argv, const std::string& input,
                          std::chrono::milliseconds timeout) {
  int in[2], out[2], err[2];
  if (::pipe2(in, O_CLOEXEC) || ::pipe2(out, O_CLOEXEC) || ::pipe2(err, O_CLOEXEC))
    throw std::runtime_error("cannot create pipes: " + errno_text(errno));
  pid_t pid = -1;
  try {
    pid = fork_exec(argv, {in[0], out[1], err[1]});
  } catch (...) {
    for (int fd : {in[0], in[1], out[0], out[1], err[0], err[1]}) ::close(fd);
    throw;
  }
  ::close(in[0]);
  ::close(out[1]);
  ::close(err[1]);

  ProcessResult r;
  int fds[3] = {in[1], out[0], err[0]};
  std::size_t written = 0;
  if (input.empty()) close_fd(fds[0]);
  if (fds[0] >= 0) ::fcntl(fds[0], F_SETFL, O_NONBLOCK);
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (fds[0] >= 0 || fds[1] >= 0 || fds[2] >= 0) {
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
        deadline - std::chrono::steady_clock::now());
    if (left.count() <= 0) {
      r.timed_out = true;
      ::kill(pid, SIGKILL);
      break;
    }
    pollfd p[3];
    nfds_t n = 0;
    int which[3];
    for (int i = 0; i < 3; ++i)
      if (fds[i] >= 0) {
        p[n] = pollfd{fds[i], static_cast<short>(i == 0 ? POLLOUT : POLLIN), 0};
        which[n++] = i;
      }
    const int k = ::poll(p, n, static_cast<int>(std::min<long long>(left.count(), 1000)));
    if (k < 0 && errno != EINTR) break;
    for (nfds_t j = 0; k > 0 && j < n; ++j) {
      if (p[j].revents == 0) continue;
      const int i = which[j];
      if (i == 0) {
        const ssize_t w = ::write(fds[0], input.data() + written, input.size() - written);
        if (w > 0) written += static_cast<std::size_t>(w);
        if (w < 0 && errno != EAGAIN && errno != EINTR) close_fd(fds[0]);  // EPIPE: child quit
        if (written == input.size()) close_fd(fds[0]);
        continue;
      }
      char buf[65536];
      const ssize_t got = ::read(fds[i], buf, sizeof buf);
      if (got > 0)
        (i == 1 ? r.out : r.err).append(buf, static_cast<std::size_t>(got));
      else if (got == 0 || (errno != EAGAIN && errno != EINTR))
        close_fd(fds[i]);
    }
  }
  for (auto& fd : fds) close_fd(fd);
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  if (WIFEXITED(status)) r.exit_code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.term_signal = WTERMSIG(status);
  return r;
}

int spawn(const std::vector<std::string>& argv, const std::string& log_path) {
  const int log_fd = log_path.empty() ? -1 : detail::open_log(log_path);
  try {
    const pid_t pid = fork_exec(argv, {-1, log_fd, log_fd});
    if (log_fd >= 0) ::close(log_fd);
    return pid;
  } catch (...) {
    if (log_fd >= 0) ::close(log_fd);
    throw;
  }
}

void huge_pages_for_children() {
  const char* old = std::getenv("GLIBC_TUNABLES");
  std::string v = old ? old : "";
  if (v.find("glibc.malloc.hugetlb") != std::string::npos) return;
  v += (v.empty() ? "" : ":") + std::string("glibc.malloc.hugetlb=1");
  ::setenv("GLIBC_TUNABLES", v.c_str(), 1);
}

std::string describe_exit(int status) {
  if (WIFEXITED(status)) return "exited with code " + std::to_string(WEXITSTATUS(status));
  if (WIFSIGNALED(status)) {
    const int sig = WTERMSIG(status);
    return "killed by signal " + std::to_string(sig) + " (" + ::strsignal(sig) + ")";
  }
  return "stopped (status " + std::to_string(status) + ")";
}

void write_file_atomic(const std::string& path, const std::string& content) {
  const std::string tmp = path + ".tmp." + std::to_string(::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw std::runtime_error("cannot write '" + path + "': " + errno_text(errno));
  std::size_t done = 0;
  while (done < content.size()) {
    const ssize_t w = ::write(fd, content.data() + done, content.size() - done);
    if (w < 0 && errno == EINTR) continue;
    if (w < 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      throw std::runtime_error("cannot write '" + path + "': " + errno_text(e));
    }
    done += static_cast<std::size_t>(w);
  }
  if (::close(fd) != 0 || ::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    throw std::runtime_error("cannot write '" + path + "': " + errno_text(e));
  }
}

}  // namespace wingman::util
