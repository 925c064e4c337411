#include "wingman/transport/datagram.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <algorithm>
#include <set>

namespace wingman::transport {

std::optional<std::uint32_t> route_mtu(const std::string& ipv4) {
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_port = htons(9);  // any port: connect() on UDP only picks the route
  if (::inet_pton(AF_INET, ipv4.c_str(), &a.sin_addr) != 1) return std::nullopt;
  const int s = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (s < 0) return std::nullopt;
  int mtu = 0;
  socklen_t len = sizeof mtu;
  const bool ok = ::connect(s, reinterpret_cast<const sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockopt(s, IPPROTO_IP, IP_MTU, &mtu, &len) == 0 && mtu > 0;
  ::close(s);
  if (!ok) return std::nullopt;
  return static_cast<std::uint32_t>(mtu);
}

std::uint32_t unfragmented_payload(const std::vector<std::string>& ipv4s) {
  constexpr std::uint32_t kHeaders = 20 + 8;  // IPv4 without options, UDP
  std::uint32_t size = kMaxDatagram;
  for (const auto& ip : ipv4s)
    if (const auto mtu = route_mtu(ip); mtu && *mtu > kHeaders) size = std::min(size, *mtu - kHeaders);
  return std::max(size, kMinDatagram);
}

std::uint32_t datagram_size(const DdsOptions& o) {
  // Each address once: a host map names every UAV, and many share a host (one socket each).
  std::set<std::string> ips;
  if (o.discovery == Discovery::kStatic && o.security_dir.empty())
    for (const auto& [name, entry] : parse_hosts(o.hosts, o.resolve_timeout)) ips.insert(entry.ip);
  return unfragmented_payload({ips.begin(), ips.end()});
}

}  // namespace wingman::transport
