#include "participant_ids.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/file.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cstdint>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>

#include "wingman/transport/discovery.h"

namespace wingman::launcher {
namespace fs = std::filesystem;

namespace {
/// Ids are claimed in chunks of this many (one lock file each).
constexpr int kIdChunk = 16;


bool udp_port_free(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

}  // namespace

int claim_id_base(int domain, int count, std::vector<int>& locks) {
  const int chunks = (count + kIdChunk - 1) / kIdChunk;
  const fs::path dir = fs::temp_directory_path() / "wingman-participant-ids";
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (int first = 0;; ++first) {
    const int base = first * kIdChunk;
    if (transport::rtps_port(domain, base + count - 1) + 1 > 65535)
      throw std::runtime_error("no free block of " + std::to_string(count) +
                               " participant ids on domain " + std::to_string(domain) +
                               " (other runs hold them, or the ports pass 65535)");
    std::vector<int> held;
    bool ok = true;
    for (int c = first; ok && c < first + chunks; ++c) {
      const fs::path f = dir / ("domain" + std::to_string(domain) + "-chunk" + std::to_string(c) + ".lock");
      const int fd = ::open(f.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (fd >= 0) ::close(fd);
        ok = false;
        break;
      }
      held.push_back(fd);
    }
    for (int id = base; ok && id < base + count; ++id) {
      const auto port = static_cast<int>(transport::rtps_port(domain, id));
      ok = udp_port_free(port) && udp_port_free(port + 1);
    }
    if (ok) {
      locks.insert(locks.end(), held.begin(), held.end());
      return base;
    }
    for (int fd : held) ::close(fd);
  }
}

/// Static discovery: a peer listens where the topology's participant id says (transport::rtps_port
/// and the next port); a port inside the kernel's ephemeral range can be taken, after the
/// launcher found it free, by any process's outgoing socket (Fast DDS's own among them), and
/// that peer is then never discovered (docs/performance.md#ports-in-the-ephemeral-range; the
/// tests use domains below 102). Warns when the block of ids [base, base + count) reaches into it.
void warn_if_ephemeral(int domain, int base, int count) {
  int lo = 0, hi = 0;
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  if (!(in >> lo >> hi)) return;
  const long first = transport::rtps_port(domain, base), last = transport::rtps_port(domain, base + count - 1) + 1;
  if (last < lo || first > hi) return;
  std::cerr << "warning: --domain " << domain << " with static discovery: ports " << first << " - "
            << last << " reach into the ephemeral port range " << lo << " - " << hi
            << " (net.ipv4.ip_local_port_range), where any outgoing socket may take one and its "
               "participant is then never discovered; use a domain of at most "
            << (lo - 2 - transport::rtps_port(0, base + count - 1)) / transport::kRtpsDomainGain
            << ", or reserve the ports "
               "(net.ipv4.ip_local_reserved_ports)\n";
}


}  // namespace wingman::launcher
