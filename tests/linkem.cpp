// wingman_linkem: a link emulator between network namespaces, in place of `tc netem` (which this
// project's CI kernel does not have: `tc qdisc add ... netem` says "Specified qdisc kind is
// unknown", and there is neither fq for EDT nor a module to load).
//
// For each namespace NAME=IP it creates a TUN device `wmtun` in that namespace with IP/24 (up,
// so the kernel routes the /24 over it), and forwards every IPv4 packet one namespace sends to
// an address of another after a fixed one-way delay, dropping each packet with probability
// LOSS (a seeded generator). Everything above IP is the kernel's and Fast DDS's own: UDP
// sockets, IP fragmentation and reassembly, RTPS retransmission. Like netem on both veth ends
// it delays every packet once per hop; unlike netem it keeps packets in order (no jitter).
//
//   wingman_linkem --ns A=10.7.0.1 --ns B=10.7.0.2 [--ns ...] --delay-ms 20 --loss 0.05 --seed 1
//
// Prints "linkem: ready" once every device is up; on SIGTERM or SIGINT prints what it did
// ("linkem: forwarded N packets (B bytes), lost L, unroutable U, overflow O, fragments F, delay
// D ms"; F: the IP fragments among the packets it read, lost or not) and
// exits 0. Bad options or a namespace it cannot enter: a message naming it, exit 2. The devices
// are gone when it exits (they belong to its file descriptors). Needs CAP_NET_ADMIN and
// CAP_SYS_ADMIN (setns).
#include <arpa/inet.h>
#include <fcntl.h>
#include <linux/if.h>
#include <linux/if_tun.h>
#include <netinet/in.h>
#include <poll.h>
#include <sched.h>
#include <signal.h>
#include <sys/ioctl.h>
#include <sys/socket.h>
#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstring>
#include <deque>
#include <iostream>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

using Clock_t = std::chrono::steady_clock;

volatile std::sig_atomic_t g_stop = 0;
void on_signal(int) { g_stop = 1; }

struct Host {
  std::string ns;
  std::string ip;
  in_addr addr{};
  int fd = -1;
};

std::runtime_error sys_error(const std::string& what) {
  return std::runtime_error(what + ": " + std::strerror(errno));
}

/// Creates `wmtun` in namespace h.ns with h.ip/24, up; returns its fd (non-blocking).
int open_tun(const Host& h) {
  const int self = ::open("/proc/self/ns/net", O_RDONLY | O_CLOEXEC);
  if (self < 0) throw sys_error("cannot open /proc/self/ns/net");
  const std::string path = "/run/netns/" + h.ns;
  const int target = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (target < 0) {
    ::close(self);
    throw sys_error("--ns " + h.ns + "=" + h.ip + ": cannot open " + path + " (no such network namespace?)");
  }
  if (::setns(target, CLONE_NEWNET) != 0) {
    ::close(self);
    ::close(target);
    throw sys_error("--ns " + h.ns + ": cannot enter the namespace (needs CAP_SYS_ADMIN)");
  }
  ::close(target);
  int fd = -1, sock = -1;
  std::string error;
  try {
    fd = ::open("/dev/net/tun", O_RDWR | O_NONBLOCK | O_CLOEXEC);
    if (fd < 0) throw sys_error("cannot open /dev/net/tun");
    ifreq ifr{};
    ifr.ifr_flags = IFF_TUN | IFF_NO_PI;
    std::strncpy(ifr.ifr_name, "wmtun", IFNAMSIZ - 1);
    if (::ioctl(fd, TUNSETIFF, &ifr) != 0) throw sys_error("--ns " + h.ns + ": cannot create the TUN device wmtun");
    sock = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
    if (sock < 0) throw sys_error("socket");
    auto set_addr = [&](unsigned long req, in_addr a, const char* what) {
      ifreq r{};
      std::strncpy(r.ifr_name, "wmtun", IFNAMSIZ - 1);
      sockaddr_in sin{};
      sin.sin_family = AF_INET;
      sin.sin_addr = a;
      std::memcpy(&r.ifr_addr, &sin, sizeof sin);
      if (::ioctl(sock, req, &r) != 0) throw sys_error("--ns " + h.ns + ": cannot set the " + what + " of wmtun");
    };
    set_addr(SIOCSIFADDR, h.addr, "address");
    in_addr mask{};
    mask.s_addr = htonl(0xffffff00u);
    set_addr(SIOCSIFNETMASK, mask, "netmask");
    ifreq up{};
    std::strncpy(up.ifr_name, "wmtun", IFNAMSIZ - 1);
    if (::ioctl(sock, SIOCGIFFLAGS, &up) != 0) throw sys_error("SIOCGIFFLAGS");
    up.ifr_flags = static_cast<short>(up.ifr_flags | IFF_UP | IFF_RUNNING);
    if (::ioctl(sock, SIOCSIFFLAGS, &up) != 0) throw sys_error("--ns " + h.ns + ": cannot bring wmtun up");
  } catch (const std::exception& e) {
    error = e.what();
  }
  if (sock >= 0) ::close(sock);
  const bool back = ::setns(self, CLONE_NEWNET) == 0;
  ::close(self);
  if (!error.empty()) {
    if (fd >= 0) ::close(fd);
    throw std::runtime_error(error);
  }
  if (!back) throw sys_error("cannot return to the original network namespace");
  return fd;
}

struct Packet {
  Clock_t::time_point due;
  std::size_t to;
  std::vector<unsigned char> bytes;
};

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"wingman_linkem: delay and loss between network namespaces over TUN devices"};
  std::vector<std::string> specs;
  double delay_ms = 0, loss = 0;
  std::uint64_t seed = 1;
  app.add_option("--ns", specs, "NAME=IPV4: a namespace (ip netns) and its address on the /24")->required();
  app.add_option("--delay-ms", delay_ms, "one-way delay of every packet [ms]")->check(CLI::Range(0.0, 10000.0));
  app.add_option("--loss", loss, "probability that a packet is dropped")->check(CLI::Range(0.0, 1.0));
  app.add_option("--seed", seed, "seed of the loss generator");
  CLI11_PARSE(app, argc, argv);

  std::vector<Host> hosts;
  try {
    for (const auto& s : specs) {
      const auto eq = s.find('=');
      Host h;
      if (eq == std::string::npos || eq == 0) throw std::invalid_argument("--ns " + s + ": expected NAME=IPV4");
      h.ns = s.substr(0, eq);
      h.ip = s.substr(eq + 1);
      if (::inet_pton(AF_INET, h.ip.c_str(), &h.addr) != 1)
        throw std::invalid_argument("--ns " + s + ": " + h.ip + " is not an IPv4 address");
      for (const auto& o : hosts)
        if (o.ns == h.ns || o.addr.s_addr == h.addr.s_addr)
          throw std::invalid_argument("--ns " + s + ": namespace or address given twice");
      if (!hosts.empty() && (ntohl(h.addr.s_addr) >> 8) != (ntohl(hosts.front().addr.s_addr) >> 8))
        throw std::invalid_argument("--ns " + s + ": every address must be on the /24 of the first");
      hosts.push_back(h);
    }
    if (hosts.size() < 2) throw std::invalid_argument("--ns: at least two namespaces");
    for (auto& h : hosts) h.fd = open_tun(h);
  } catch (const std::exception& e) {
    std::cerr << "wingman_linkem: error: " << e.what() << '\n';
    for (auto& h : hosts)
      if (h.fd >= 0) ::close(h.fd);
    return 2;
  }
  std::signal(SIGTERM, on_signal);
  std::signal(SIGINT, on_signal);
  std::signal(SIGPIPE, SIG_IGN);
  std::cout << "linkem: ready: " << hosts.size() << " namespaces, delay " << delay_ms << " ms, loss "
            << loss << ", seed " << seed << std::endl;

  std::mt19937_64 rng(seed);
  std::bernoulli_distribution drop(loss);
  const auto delay = std::chrono::duration_cast<Clock_t::duration>(std::chrono::duration<double, std::milli>(delay_ms));
  std::deque<Packet> line;  // constant delay: in order of due time
  std::uint64_t forwarded = 0, bytes = 0, lost = 0, unroutable = 0, overflow = 0, fragments = 0;
  std::vector<pollfd> fds;
  for (const auto& h : hosts) fds.push_back({h.fd, POLLIN, 0});
  std::vector<unsigned char> buf(65536);
  while (!g_stop) {
    int timeout = 100;
    if (!line.empty()) {
      const auto wait = std::chrono::ceil<std::chrono::milliseconds>(line.front().due - Clock_t::now()).count();
      timeout = static_cast<int>(std::clamp<long long>(wait, 0, 100));
    }
    const int n = ::poll(fds.data(), fds.size(), timeout);
    if (n < 0 && errno != EINTR) {
      std::cerr << "wingman_linkem: poll: " << std::strerror(errno) << '\n';
      break;
    }
    const auto now = Clock_t::now();
    for (std::size_t i = 0; n > 0 && i < fds.size(); ++i) {
      if (!(fds[i].revents & POLLIN)) continue;
      for (;;) {  // drain
        const ssize_t len = ::read(fds[i].fd, buf.data(), buf.size());
        if (len <= 0) break;
        if (len < 20 || (buf[0] >> 4) != 4) {
          ++unroutable;
          continue;
        }
        in_addr dst{};
        std::memcpy(&dst, buf.data() + 16, 4);
        std::size_t to = hosts.size();
        for (std::size_t j = 0; j < hosts.size(); ++j)
          if (hosts[j].addr.s_addr == dst.s_addr) to = j;
        if (to == hosts.size() || to == i) {
          ++unroutable;
          continue;
        }
        // A fragment has More Fragments set or a non-zero offset (flags and offset: bytes 6-7).
        if (((buf[6] & 0x3f) | buf[7]) != 0) ++fragments;
        if (drop(rng)) {
          ++lost;
          continue;
        }
        line.push_back({now + delay, to, std::vector<unsigned char>(buf.begin(), buf.begin() + len)});
      }
    }
    while (!line.empty() && line.front().due <= Clock_t::now()) {
      const Packet& p = line.front();
      if (::write(hosts[p.to].fd, p.bytes.data(), p.bytes.size()) == static_cast<ssize_t>(p.bytes.size())) {
        ++forwarded;
        bytes += p.bytes.size();
      } else {
        ++overflow;
      }
      line.pop_front();
    }
  }
  std::cout << "linkem: forwarded " << forwarded << " packets (" << bytes << " bytes), lost " << lost
            << ", unroutable " << unroutable << ", overflow " << overflow << ", fragments " << fragments
            << ", delay " << delay_ms << " ms"
            << std::endl;
  for (auto& h : hosts) ::close(h.fd);
  return 0;
}
