// wingman/transport/datagram.h: how large a UDP datagram a run's participants send. Fast DDS
// sends a message of up to its transport's maxMessageSize (64 KB by default) as one UDP
// datagram, and the kernel splits a datagram larger than the route's MTU into IP fragments: a
// lockstep batch of 1462 steps is ~110 fragments on a 1500-byte link, and one lost fragment
// loses the whole datagram (its repair is the whole datagram again). Worse, the fragments of a
// datagram with one missing wait in the receiver's reassembly queue for 30 s
// (net.ipv4.ipfrag_time); past 4 MB of them (ipfrag_high_thresh) the kernel drops every new
// fragment: a lossy link then loses nearly everything (docs/performance.md#real-links). Messages
// no larger than the route's MTU make Fast DDS fragment them itself (DATA_FRAG), and a lost
// packet costs the repair of one fragment.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wingman/transport/discovery.h"

namespace wingman::transport {

/// Fast DDS's default (and largest) UDP message size [bytes].
inline constexpr std::uint32_t kMaxDatagram = 65500;
/// The smallest message size used, whatever a route says [bytes] (IPv4's minimum reassembly
/// size, 576, less the IPv4 and UDP headers).
inline constexpr std::uint32_t kMinDatagram = 548;

/// The MTU of this host's route to `ipv4` [bytes] (Linux IP_MTU of a UDP socket connected to
/// it: 65536 for an address of this host, the interface's MTU otherwise); nullopt when `ipv4`
/// is no IPv4 address or has no route.
std::optional<std::uint32_t> route_mtu(const std::string& ipv4);

/// The largest UDP payload that reaches every address of `ipv4s` unfragmented: the smallest
/// route_mtu less 28 bytes (IPv4 and UDP headers), within [kMinDatagram, kMaxDatagram];
/// kMaxDatagram for none (or only addresses of this host). Addresses without a route are
/// skipped.
std::uint32_t unfragmented_payload(const std::vector<std::string>& ipv4s);

/// The UDP message size of a participant with options `o` (its transport's maxMessageSize).
/// Every participant of a run must agree (Fast DDS's receive buffer is this size too, and a
/// larger datagram is dropped), so it depends on the run, not on the participant: static
/// discovery, unfragmented_payload over every address of the host map (none: this host only,
/// kMaxDatagram); otherwise kMaxDatagram: simple discovery's peers are unknown beforehand, a
/// Discovery Server, which need not be wingman's, sends 64 KB datagrams of discovery data that
/// a participant with a smaller size would drop, and with DDS-Security (security_dir) Fast DDS
/// 2.9.1's secure endpoint discovery does not get through with datagrams of 1472 bytes (v7 across
/// namespaces: no endpoint matched in 60 s). Throws std::invalid_argument as parse_hosts.
std::uint32_t datagram_size(const DdsOptions& o);

}  // namespace wingman::transport
