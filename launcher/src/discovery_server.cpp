#include "discovery_server.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <fstream>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "wingman/transport/participant.h"
#include "wingman/util/process.h"

namespace wingman::launcher {
namespace fs = std::filesystem;
using Clock_t = std::chrono::steady_clock;

namespace {
/// How often the start-up looks for the server's "Server is running" line in its log: every run
/// with a Discovery Server of its own waits for that line, so it is seen soon after it is written.
constexpr std::chrono::milliseconds kReadyPoll{5};
/// How often stop() looks whether the server has exited after SIGTERM (at most 3 s, then
/// SIGKILL).
constexpr std::chrono::milliseconds kExitPoll{1};

/// A UDP port on 127.0.0.1 that is free now (the kernel's pick for port 0).
std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error("cannot open a UDP socket to find a free port");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot find a free UDP port on 127.0.0.1");
  return ntohs(a.sin_port);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

LocalDiscoveryServer::LocalDiscoveryServer(const fs::path& log) : log_(log) {
  const std::uint16_t port = free_udp_port();
  address_ = "127.0.0.1:" + std::to_string(port);
  // Its profile (wingman's sync period and buffers) next to its log, for whoever looks.
  const fs::path xml = fs::path(log).replace_extension(".xml");
  util::write_file_atomic(xml.string(), transport::discovery_server_xml());
  pid_ = util::spawn({"fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p",
                      std::to_string(port), "-x", xml.string()},
                     log.string());
  const auto deadline = Clock_t::now() + std::chrono::seconds(10);
  for (;;) {  // ready when it says so; refuse when it exits or stays silent
    if (read_text(log).find("Server is running") != std::string::npos) return;
    int st = 0;
    if (::waitpid(pid_, &st, WNOHANG) == pid_) {
      pid_ = -1;
      throw std::runtime_error("the discovery server (fast-discovery-server on " + address_ + ") " +
                               util::describe_exit(st) + ": " + read_text(log));
    }
    if (Clock_t::now() > deadline) {
      stop();
      throw std::runtime_error("the discovery server on " + address_ +
                               " did not report ready within 10 s (log: " + log.string() + ")");
    }
    std::this_thread::sleep_for(kReadyPoll);
  }
}

void LocalDiscoveryServer::stop() {
  if (pid_ <= 0) return;
  ::kill(pid_, SIGTERM);
  const auto until = Clock_t::now() + std::chrono::seconds(3);
  int st = 0;
  rusage ru{};
  while (::wait4(pid_, &st, WNOHANG, &ru) != pid_) {
    if (Clock_t::now() > until) {
      ::kill(pid_, SIGKILL);
      while (::wait4(pid_, &st, 0, &ru) < 0 && errno == EINTR) {
      }
      break;
    }
    std::this_thread::sleep_for(kExitPoll);
  }
  reaped(st, ru);
}

}  // namespace wingman::launcher
