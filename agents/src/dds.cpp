#include "wingman/agents/dds.h"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/domain/DomainParticipantListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/attributes/ServerAttributes.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPLocator.h>
#include <fastrtps/types/TypeObjectFactory.h>
#include <fastdds/dds/log/Log.hpp>
#include <spdlog/spdlog.h>
#include <netdb.h>
#include <arpa/inet.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "wingman/agents/security.h"
#include "wingman/topology/formation.h"

namespace wingman::agents {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;

void Notifier::notify() {
  {
    std::lock_guard<std::mutex> lock(m_);
    pending_ = true;
  }
  cv_.notify_all();
}

bool Notifier::wait_for(std::chrono::milliseconds timeout) {
  std::unique_lock<std::mutex> lock(m_);
  const bool got = cv_.wait_for(lock, timeout, [this] { return pending_; });
  pending_ = false;
  return got;
}

namespace {

/// fastddsgen 2.3's keyed PubSubTypes compute instance keys in shared member buffers (m_keyBuffer,
/// m_md5) without a lock, and one type object serves every writer and reader of a type in a
/// participant: a follower's writer (main thread) and its leader's reader (receive thread) raced
/// and produced a wrong key, and the sample was dropped ("History has reached the maximum number
/// of instances"; a batch missing in lockstep). Serialize getKey.
template <class T>
class KeyLocked : public T {
 public:
  bool getKey(void* data, eprosima::fastrtps::rtps::InstanceHandle_t* handle,
              bool force_md5) override {
    std::lock_guard<std::mutex> lock(m_);
    return T::getKey(data, handle, force_md5);
  }

 private:
  std::mutex m_;
};

// ---- every QoS choice of wingman ---------------------------------------------------------
//
// Samples, lockstep: flow control is the application's own (credits, kLockstepWindow in dds.h):
// every reader reports on wingman/consumed how far it has taken a UAV's samples, and that UAV's
// agent never publishes more than the window ahead of its slowest reader. A slow consumer slows
// its producers, nothing is dropped, memory stays bounded. DDS only carries the data: RELIABLE,
// KEEP_ALL, VOLATILE, with limits far above what the window lets through, and a short
// heartbeat period so that acknowledged samples leave the writer's history quickly.
// Not relying on DDS resource limits for back-pressure keeps the flow control independent of
// vendor semantics (in Fast DDS a VOLATILE KEEP_ALL writer at its limit discards its oldest
// sample, and a rejected sample's fate depends on the version).
constexpr std::uint32_t kReceiveBuffer = 1u << 20;  // [bytes]
constexpr int kLockstepLimit = 4096;  // messages, never reached with the window
const eprosima::fastrtps::Duration_t kHeartbeat{0, 20000000};  // 20 ms
/// Sample and record writers: a lost datagram is repaired after at most this long. At 20 ms the
/// event thread of every agent woke 50 times a second to heartbeat a monitor slow to
/// acknowledge (a third of a leaf's CPU in a 200-UAV lockstep run, BENCHMARKS.md).
const eprosima::fastrtps::Duration_t kStreamHeartbeat{0, 100000000};  // 100 ms
// Samples, realtime: BEST_EFFORT + KEEP_LAST: a follower plays its leader's samples back
// through its jitter buffer (sim/links.h), so a lost message leaves the one before it in use; no
// acknowledgments or heartbeats (half the messages of RELIABLE, which matters at 100 agents
// x 100 Hz), and a writer never blocks. Records, realtime: RELIABLE + KEEP_LAST (they are the
// trajectory; the monitor holds the last sample over a gap if it ever falls that far behind,
// and says so).
constexpr int kRealtimeDepth = 256;
// The reader keeps the last 32 messages (320 ms at 100 Hz) until the follower takes them: a
// follower that falls behind still finds the steps its playout needs (with 4, an overloaded
// 100-UAV run lost whole stretches of 280 steps, and the reference jumped over them).
constexpr int kRealtimeSampleDepth = 32;
// Status and control: RELIABLE + TRANSIENT_LOCAL, KEEP_LAST: a late joiner sees each agent's
// last status and the last commands.
constexpr int kControlDepth = 4;
/// Discovery Server sync period (clients: how often they announce themselves until the server
/// has them; the server: how soon it runs again while what it relayed is not acknowledged).
/// Fast DDS's 450 ms made every agent wait ~0.5 s between its DDS entities and READY: tree50
/// ready after 1.9 s instead of 2.5 s with 20 - 50 ms (BENCHMARKS.md, "Page faults, the
/// Discovery Server's period, gettid").
const Duration_t kServerSync{0, 50'000'000};  // 50 ms

/// The two per-UAV data streams: every step for the followers, the recorded steps for the
/// monitor. They differ in realtime only (see above).
enum class Stream { kSamples, kRecords };

/// What writers and readers of a stream share.
template <class Qos>
void stream_qos(Qos& q, Clock clock, Stream stream) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = VOLATILE_DURABILITY_QOS;
  if (clock == Clock::kLockstep) {
    q.history().kind = KEEP_ALL_HISTORY_QOS;
    q.resource_limits().max_instances = 1;  // one UAV per topic
    q.resource_limits().max_samples = kLockstepLimit;
    q.resource_limits().max_samples_per_instance = kLockstepLimit;
    q.resource_limits().allocated_samples = 16;
  } else if (stream == Stream::kSamples) {  // realtime samples: newest wins
    q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = kRealtimeSampleDepth;
  } else {
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = kRealtimeDepth;
  }
  q.endpoint().history_memory_policy = eprosima::fastrtps::rtps::DYNAMIC_REUSABLE_MEMORY_MODE;
  q.data_sharing().off();
}

DataWriterQos stream_writer_qos(Clock clock, Stream stream) {
  DataWriterQos q = DATAWRITER_QOS_DEFAULT;
  stream_qos(q, clock, stream);
  q.reliability().max_blocking_time = Duration_t(0, 100'000'000);  // 100 ms, then retry
  q.reliable_writer_qos().times.heartbeatPeriod = kStreamHeartbeat;
  q.publish_mode().kind = SYNCHRONOUS_PUBLISH_MODE;
  return q;
}

DataReaderQos stream_reader_qos(Clock clock, Stream stream) {
  DataReaderQos q = DATAREADER_QOS_DEFAULT;
  stream_qos(q, clock, stream);
  return q;
}

/// Keyed topics with one instance per UAV (status) or per (reader, UAV) pair (consumed): room
/// for every instance of the largest formation. Fast DDS's default of 10 instances silently
/// dropped the statuses of the 11th UAV on ("History has reached the maximum number of
/// instances").
constexpr int kMaxKeyInstances = 2 * (static_cast<int>(topology::kMaxUavs) + 1);

template <class Qos>
void keyed_limits(Qos& q, int depth) {
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = depth;
  q.resource_limits().max_instances = kMaxKeyInstances;
  q.resource_limits().max_samples_per_instance = depth;
  q.resource_limits().max_samples = kMaxKeyInstances * depth;
  q.resource_limits().allocated_samples = 64;
}

template <class Qos>
void consumed_qos(Qos& q) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  // TRANSIENT_LOCAL: a credit written before the writer and reader matched still arrives.
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  keyed_limits(q, 1);  // per (reader, uav): only the newest matters
}

template <class Qos>
void status_qos(Qos& q) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  keyed_limits(q, kControlDepth);
}
/// Writers whose acknowledgment someone waits for (an agent's DONE) heartbeat every 20 ms, not
/// Fast DDS's 3 s, so that the wait ends as soon as the reader has the sample.
void fast_heartbeat(DataWriterQos& q) { q.reliable_writer_qos().times.heartbeatPeriod = kHeartbeat; }

template <class Qos>
void control_qos(Qos& q) {
  q.reliability().kind = RELIABLE_RELIABILITY_QOS;
  q.durability().kind = TRANSIENT_LOCAL_DURABILITY_QOS;
  q.history().kind = KEEP_LAST_HISTORY_QOS;
  q.history().depth = kControlDepth;
}

/// The metatraffic (discovery) unicast port of participant `id` in `domain` under RTPS's
/// default mapping (port base 7400, domain gain 250, participant gain 2, offset 10); its data
/// port is the next one. Ids above 119 run into the next domain's block (README, "Ports").
/// Throws std::invalid_argument naming `who` when the port would pass 65535 (Fast DDS would
/// exit the process).
std::uint32_t discovery_port(int domain, int id, const std::string& who) {
  const long port = 7410L + 250L * domain + 2L * id;
  if (id < 0 || port + 1 > 65535)
    throw std::invalid_argument("participant id " + std::to_string(id) + " of " + who +
                                " on domain " + std::to_string(domain) + " needs UDP port " +
                                std::to_string(port + 1) +
                                ": expected ids with 7411 + 250 * domain + 2 * id <= 65535");
  return static_cast<std::uint32_t>(port);
}

/// Discovery by unicast only: metatraffic on every interface at the port the participant id
/// gives, and no multicast locator (a non-empty unicast list and an empty multicast one keep
/// Fast DDS from adding its defaults).
void unicast_metatraffic_only(DomainParticipantQos& q) {
  auto& b = q.wire_protocol().builtin;
  b.metatrafficMulticastLocatorList.clear();
  eprosima::fastrtps::rtps::Locator_t any;  // UDPv4, every interface, port from the id
  any.kind = LOCATOR_KIND_UDPv4;
  b.metatrafficUnicastLocatorList.push_back(any);
}

DomainParticipantQos participant_qos(const DdsOptions& o, const std::string& name) {
  DomainParticipantQos q = PARTICIPANT_QOS_DEFAULT;
  q.name(name);
  check_dds_options(o);
  if (!o.security_dir.empty()) {
    // Checked by us first: a bad file is then an error naming it, never a Fast DDS abort.
    if (o.identity.empty()) throw std::logic_error("DdsOptions::identity is empty with security on");
    const security::Files f = security::files(o.security_dir, o.identity);
    security::check(f);
    for (const auto& [k, v] : security::properties(f)) q.properties().properties().emplace_back(k, v);
  }
  // Participant lease: infinite, so peers never run a lease check on us. Fast DDS 2.9.1 (as
  // Debian builds it, assertions on) races a remote participant's lease check against its
  // removal: with 51 processes on two cores, a monitor aborted in
  // PDP::check_remote_participant_liveliness ("GUID_t::unknown() != remote_participant->m_guid")
  // while the agents left, first with a 3 s lease and again with a 10 s one. Liveness comes from
  // the application instead (the advice for 2.9 anyway): the launcher reaps its agents
  // and names the one that died; every agent and the monitor fail after --stall-timeout without
  // progress; a participant that leaves cleanly is still removed at once.
  q.wire_protocol().builtin.discovery_config.leaseDuration = eprosima::fastrtps::c_TimeInfinite;
  q.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = Duration_t(5, 0);
  q.wire_protocol().participant_id = o.participant_id;
  // Send buffers on demand: by default a participant allocates and zeroes one 64 KiB buffer per
  // thread that may send (3 plus one per receiving thread) when it is created, a third of its
  // creation's CPU here (perf, BENCHMARKS.md "Fork server"); one is enough to start with.
  q.allocation().send_buffers.preallocated_number = 1;
  q.allocation().send_buffers.dynamic = true;
  if (o.discovery == Discovery::kStatic) {
    // Discovery from the topology: announcements (SPDP) go by unicast to the peers' metatraffic
    // ports only, and nothing listens on multicast (a non-empty metatraffic unicast list and an
    // empty multicast one keep Fast DDS from adding its default multicast locators). A peer that
    // starts later is met when its own announcements, which list us, arrive: Fast DDS answers a
    // newly discovered participant at once. No one relays discovery data: an agent meets O(its
    // degree) participants, exchanges endpoints with those only, and only the monitor and the launcher meet N.
    if (!o.discovery_server.empty())
      throw std::invalid_argument("static discovery and --discovery-server exclude each other");
    unicast_metatraffic_only(q);
    auto& b = q.wire_protocol().builtin;
    // A lost announcement (a peer not up yet, a socket buffer full under load) is repaired by
    // the next periodic one: every second here, not every 5 s (seen: paper pairs ready after
    // 6.9 s instead of 1 s on a loaded host). Unicast to a handful of peers, so cheap; the first
    // second sends ten.
    b.discovery_config.leaseDuration_announcementperiod = Duration_t(1, 0);
    b.discovery_config.initial_announcements.count = 10;
    b.discovery_config.initial_announcements.period = Duration_t(0, 100'000'000);
    for (const Peer& p : o.peers) {
      eprosima::fastrtps::rtps::Locator_t loc;
      eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, p.ip);
      loc.port = discovery_port(o.domain, p.participant_id, p.name);
      b.initialPeersList.push_back(loc);
    }
  } else if (o.discovery == Discovery::kServer && o.discovery_server.empty()) {
    throw std::invalid_argument("--discovery server needs --discovery-server HOST:PORT");
  } else if (!o.discovery_server.empty()) {
    // Discovery Server (v2 in Fast DDS 2.9): the server relays to a client only the discovery
    // data of participants with which it shares a topic (a writer and a reader of it), so an
    // agent meets its leader, its followers, the monitor and the launcher: O(N) discovery
    // traffic for the formation instead of O(N^2). Needs no multicast.
    const ServerAddress a = parse_server_address(o.discovery_server, "--discovery-server");
    auto& dc = q.wire_protocol().builtin.discovery_config;
    dc.discoveryProtocol = eprosima::fastrtps::rtps::DiscoveryProtocol_t::CLIENT;
    eprosima::fastdds::rtps::RemoteServerAttributes server;
    eprosima::fastdds::rtps::get_server_client_default_guidPrefix(0, server.guidPrefix);
    eprosima::fastrtps::rtps::Locator_t loc;
    eprosima::fastrtps::rtps::IPLocator::setIPv4(loc, a.ip);
    loc.port = a.port;
    server.metatrafficUnicastLocatorList.push_back(loc);
    dc.m_DiscoveryServers.push_back(server);
    dc.discoveryServer_client_syncperiod = kServerSync;  // until the server has our DATA(p)
    // With an id of ours (the launcher's numbering), unicast only, as with static discovery: no
    // one sends a client multicast, and Fast DDS's default multicast locator cost every
    // participant a socket, a group membership and a receive thread. Without one, Fast DDS's
    // defaults, which move to a free port when the default one is taken.
    if (o.participant_id >= 0) unicast_metatraffic_only(q);
  }
  if (o.transport == "udp") {
    q.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    // 1 MiB socket receive buffers (the kernel caps them at net.core.rmem_max, silently; Debian's
    // default 208 KiB is what Fast DDS took until now): at start-up every participant of a large
    // formation receives a burst of discovery data at once, and what overflowed the buffer had to
    // wait for a resend. tree200 in lockstep: all ready after 17 s instead of 23 - 29 s
    // (BENCHMARKS.md, "Receive buffers").
    udp->receiveBufferSize = kReceiveBuffer;
    q.transport().user_transports.push_back(udp);
  } else if (o.transport != "shm") {
    throw std::invalid_argument("--transport " + o.transport + ": expected udp or shm");
  }
  return q;
}

}  // namespace

std::string discovery_server_xml() {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
         "<!-- written by wingman run for its fast-discovery-server (-x): wingman's receive buffers\n"
         "     and Discovery Server sync period (agents/src/dds.cpp) -->\n"
         "<dds xmlns=\"http://www.eprosima.com/XMLSchemas/fastRTPS_Profiles\">\n"
         "  <profiles>\n"
         "    <transport_descriptors>\n"
         "      <transport_descriptor>\n"
         "        <transport_id>wingman_udp</transport_id>\n"
         "        <type>UDPv4</type>\n"
         "        <receiveBufferSize>" + std::to_string(kReceiveBuffer) + "</receiveBufferSize>\n"
         "      </transport_descriptor>\n"
         "    </transport_descriptors>\n"
         "    <participant profile_name=\"wingman_discovery_server\" is_default_profile=\"true\">\n"
         "      <rtps>\n"
         "        <userTransports><transport_id>wingman_udp</transport_id></userTransports>\n"
         "        <useBuiltinTransports>false</useBuiltinTransports>\n"
         "        <builtin>\n"
         "          <discovery_config>\n"
         "            <discoveryProtocol>SERVER</discoveryProtocol>\n"
         "            <clientAnnouncementPeriod><sec>" + std::to_string(kServerSync.seconds) +
         "</sec><nanosec>" + std::to_string(kServerSync.nanosec) + "</nanosec></clientAnnouncementPeriod>\n"
         "          </discovery_config>\n"
         "        </builtin>\n"
         "      </rtps>\n"
         "    </participant>\n"
         "  </profiles>\n"
         "</dds>\n";
}

void check_dds_options(const DdsOptions& o) {
  if (!o.security_dir.empty() && (o.discovery == Discovery::kServer || !o.discovery_server.empty()))
    throw std::invalid_argument(
        "--security with a Discovery Server (--discovery server" +
        (o.discovery_server.empty() ? std::string(")") : " " + o.discovery_server + ")") +
        ": Fast DDS 2.9 cannot secure a Discovery Server (its support starts in 2.10); use --discovery static "
        "(the default of wingman run: unicast peers from the topology) or --discovery simple, "
        "which work with security");
}

/// HOST (an IPv4 address or a name resolved to one) as a dotted quad; `bad` makes the error.
template <class Bad>
std::string resolve_ipv4(const std::string& host, const Bad& bad) {
  in_addr v4{};
  if (::inet_pton(AF_INET, host.c_str(), &v4) == 1) return host;
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* res = nullptr;
  const int rc = ::getaddrinfo(host.c_str(), nullptr, &hints, &res);
  if (rc != 0 || !res) throw bad("cannot resolve " + host + " to an IPv4 address (" + ::gai_strerror(rc) + ")");
  char buf[INET_ADDRSTRLEN] = {};
  ::inet_ntop(AF_INET, &reinterpret_cast<sockaddr_in*>(res->ai_addr)->sin_addr, buf, sizeof buf);
  ::freeaddrinfo(res);
  return buf;
}

ServerAddress parse_server_address(const std::string& text, const std::string& what) {
  const auto colon = text.rfind(':');
  const auto bad = [&](const std::string& why) {
    return std::invalid_argument(what + " " + text + ": " + why);
  };
  if (colon == std::string::npos || colon == 0 || colon + 1 == text.size())
    throw bad("expected HOST:PORT (e.g. 127.0.0.1:11811)");
  const std::string host = text.substr(0, colon), port = text.substr(colon + 1);
  if (port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5 ||
      std::stoi(port) < 1 || std::stoi(port) > 65535)
    throw bad("the port must be a number in 1..65535");
  ServerAddress a;
  a.port = static_cast<std::uint16_t>(std::stoi(port));
  a.ip = resolve_ipv4(host, bad);
  return a;
}

std::string to_string(Discovery d) {
  switch (d) {
    case Discovery::kSimple: return "simple";
    case Discovery::kServer: return "server";
    case Discovery::kStatic: return "static";
  }
  return "?";
}

int default_participant_id(const topology::Formation& f, const std::string& name) {
  if (name == "launcher") return 0;
  if (name == "monitor") return 1;
  const auto i = f.find(name);
  if (!i)
    throw std::invalid_argument("'" + name + "' is no UAV of the topology " + f.name() +
                                " (nor monitor or launcher)");
  const auto& order = f.topological_order();
  return 2 + static_cast<int>(std::find(order.begin(), order.end(), *i) - order.begin());
}

std::map<std::string, HostEntry> parse_hosts(const std::string& text) {
  std::string items = text;
  std::string where = "--hosts";
  if (!text.empty() && text[0] == '@') {
    where = "--hosts file " + text.substr(1);
    std::ifstream in(text.substr(1));
    if (!in) throw std::invalid_argument("--hosts " + text + ": cannot read " + text.substr(1));
    items.clear();
    for (std::string line; std::getline(in, line);) items += line.substr(0, line.find('#')) + "\n";
  }
  for (char& c : items)
    if (c == ',' || c == '\n' || c == '\t' || c == '\r') c = ' ';
  std::map<std::string, HostEntry> map;
  std::istringstream words(items);
  for (std::string item; words >> item;) {
    const auto bad = [&](const std::string& why) {
      return std::invalid_argument(where + ": '" + item + "': " + why);
    };
    const auto eq = item.find('=');
    if (eq == std::string::npos || eq == 0 || eq + 1 == item.size())
      throw bad("expected NAME=HOST or NAME=HOST:ID (NAME a UAV id, monitor or launcher)");
    const std::string name = item.substr(0, eq);
    std::string host = item.substr(eq + 1);
    HostEntry e;
    const auto colon = host.rfind(':');
    if (colon != std::string::npos) {
      const std::string id = host.substr(colon + 1);
      if (id.empty() || id.size() > 5 || id.find_first_not_of("0123456789") != std::string::npos)
        throw bad("the participant id after ':' must be a number 0..32000");
      e.participant_id = std::stoi(id);
      host = host.substr(0, colon);
      if (host.empty()) throw bad("expected a host before ':'");
    }
    e.ip = resolve_ipv4(host, bad);
    if (!map.emplace(name, e).second) throw bad(name + " is given twice");
  }
  return map;
}

void resolve_static_discovery(DdsOptions& o, const topology::Formation& f, const std::string& self,
                              const std::vector<std::string>& also) {
  const auto map = parse_hosts(o.hosts);
  for (const auto& [name, e] : map) default_participant_id(f, name);  // every name known
  // Where a participant is; `must`: missing from a given map is an error (else: no peer).
  const auto locate = [&](const std::string& name, bool must) -> std::optional<Peer> {
    Peer p{name, "127.0.0.1", o.id_base + default_participant_id(f, name)};
    if (!map.empty()) {
      const auto it = map.find(name);
      if (it == map.end()) {
        if (!must) return std::nullopt;
        const std::string what = name == "monitor" ? "the monitor" : "UAV " + name;
        throw std::invalid_argument(
            "--hosts: " + what + " is missing from the host map" +
            (name == self ? "" : " (a peer of " + self + ")") +
            ": expected an item " + name + "=HOST[:ID] for every UAV and the monitor");
      }
      p.ip = it->second.ip;
      if (it->second.participant_id >= 0) p.participant_id = it->second.participant_id;
    }
    discovery_port(o.domain, p.participant_id, name);
    return p;
  };
  // Two participants on one host and id would share their ports.
  std::map<std::pair<std::string, int>, std::string> ports;
  for (const std::string& name : [&] {
         std::vector<std::string> all = {"launcher", "monitor"};
         for (const auto& u : f.uavs()) all.push_back(u.id);
         return all;
       }()) {
    const auto p = locate(name, false);
    if (!p) continue;
    const auto [it, fresh] = ports.emplace(std::make_pair(p->ip, p->participant_id), name);
    if (!fresh)
      throw std::invalid_argument("--hosts: " + it->second + " and " + name +
                                  " have the same host and participant id (" + p->ip + ":" +
                                  std::to_string(p->participant_id) + "): they would share ports");
  }
  const int mine = locate(self, true)->participant_id;
  if (o.participant_id >= 0 && o.participant_id != mine)
    throw std::invalid_argument("--participant-id " + std::to_string(o.participant_id) + " of " +
                                self + " contradicts static discovery, which gives it id " +
                                std::to_string(mine));
  o.participant_id = mine;
  std::vector<std::string> names;
  if (self == "launcher") {
    // The launcher's control messages (STOP, and RUN_LOST when an agent dies, which the agents
    // act on) go to every agent: it meets N too, with its one writer.
    names.push_back("monitor");
    for (const auto& u : f.uavs()) names.push_back(u.id);
  } else if (self == "monitor") {
    names.push_back("launcher");
    for (const auto& u : f.uavs()) names.push_back(u.id);
  } else {
    default_participant_id(f, self);
    const topology::UavIndex me = *f.find(self);
    const auto& u = f.uav(me);
    names.push_back("monitor");
    names.push_back("launcher");
    if (u.leader) names.push_back(f.uav(*u.leader).id);
    for (auto b : u.backups) names.push_back(f.uav(b).id);
    for (auto c : u.children) names.push_back(f.uav(c).id);
    for (topology::UavIndex j = 0; j < f.size(); ++j)  // the UAVs we are a backup leader of
      for (auto b : f.uav(j).backups)
        if (b == me) names.push_back(f.uav(j).id);
    names.insert(names.end(), also.begin(), also.end());
  }
  o.peers.clear();
  for (const auto& n : names) {
    if (std::any_of(o.peers.begin(), o.peers.end(), [&](const Peer& p) { return p.name == n; }))
      continue;
    if (auto p = locate(n, n != "launcher")) o.peers.push_back(*p);
  }
}

DdsOptions for_participant(DdsOptions o, const topology::Formation& f, const std::string& self,
                           const std::vector<std::string>& also) {
  if (o.discovery == Discovery::kStatic) resolve_static_discovery(o, f, self, also);
  return o;
}

/// Participants and remote endpoints this participant discovered (names and topics only).
class Dds::DiscoveryRecord : public DomainParticipantListener {
 public:
  void on_participant_discovery(DomainParticipant*,
                                eprosima::fastrtps::rtps::ParticipantDiscoveryInfo&& info) override {
    using S = eprosima::fastrtps::rtps::ParticipantDiscoveryInfo;
    const std::string name = info.info.m_participantName.to_string();
    std::lock_guard<std::mutex> lock(m_);
    if (info.status == S::DISCOVERED_PARTICIPANT) participants_.insert(name);
    else if (info.status == S::REMOVED_PARTICIPANT || info.status == S::DROPPED_PARTICIPANT)
      participants_.erase(name);
  }
  void on_subscriber_discovery(DomainParticipant*,
                               eprosima::fastrtps::rtps::ReaderDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::ReaderDiscoveryInfo::DISCOVERED_READER) return;
    std::lock_guard<std::mutex> lock(m_);
    ++readers_[info.info.topicName().to_string()];
  }
  void on_publisher_discovery(DomainParticipant*,
                              eprosima::fastrtps::rtps::WriterDiscoveryInfo&& info) override {
    if (info.status != eprosima::fastrtps::rtps::WriterDiscoveryInfo::DISCOVERED_WRITER) return;
    std::lock_guard<std::mutex> lock(m_);
    ++writers_[info.info.topicName().to_string()];
  }
  std::string describe(const std::string& participant, const std::string& topic) {
    std::lock_guard<std::mutex> lock(m_);
    const auto count = [&](const std::map<std::string, int>& m) {
      const auto it = m.find(topic);
      return std::to_string(it == m.end() ? 0 : it->second);
    };
    return "participant '" + participant + "' " +
           (participants_.count(participant) ? "discovered" : "not discovered") + ", " + topic +
           ": " + count(writers_) + " writer(s), " + count(readers_) + " reader(s) known (ours included)";
  }

 private:
  std::mutex m_;
  std::set<std::string> participants_;
  std::map<std::string, int> writers_, readers_;
};

std::string Dds::discovery_of(const std::string& participant_name, const std::string& topic) const {
  return record_->describe(participant_name, topic);
}

Dds::Dds(const DdsOptions& options, const std::string& name)
    : options_(options), record_(std::make_unique<DiscoveryRecord>()) {
  if (options.domain < 0 || options.domain > 232)
    throw std::invalid_argument("--domain " + std::to_string(options.domain) + ": expected 0..232");
  if (options.participant_id >= 0) discovery_port(options.domain, options.participant_id, name);
  auto* factory = DomainParticipantFactory::get_instance();
  // The listener only records discovery (StatusMask::none(): no entity status reaches it).
  participant_ = factory->create_participant(static_cast<DomainId_t>(options.domain),
                                              participant_qos(options, name), record_.get(),
                                              StatusMask::none());
  if (!participant_)
    throw std::runtime_error("cannot create a DDS participant on domain " +
                             std::to_string(options.domain));
  for (TypeSupport t : {TypeSupport(new KeyLocked<msg::UavSamplesPubSubType>()),
                        TypeSupport(new KeyLocked<msg::UavRecordsPubSubType>()),
                        TypeSupport(new KeyLocked<msg::AgentStatusPubSubType>()),
                        TypeSupport(new msg::RunControlPubSubType()),
                        TypeSupport(new KeyLocked<msg::ConsumedPubSubType>())})
    t.register_type(participant_);
  PublisherQos pq = PUBLISHER_QOS_DEFAULT;
  pq.partition().push_back(("wingman/" + options.run).c_str());
  SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
  sq.partition().push_back(("wingman/" + options.run).c_str());
  publisher_ = participant_->create_publisher(pq);
  subscriber_ = participant_->create_subscriber(sq);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create DDS publisher/subscriber");
}

Dds::~Dds() {
  if (!participant_) return;
  participant_->delete_contained_entities();
  DomainParticipantFactory::get_instance()->delete_participant(participant_);
}

dds::Topic* Dds::topic(const std::string& name, const std::string& type) {
  auto it = topics_.find(name);
  if (it != topics_.end()) return it->second;
  Topic* t = participant_->create_topic(name, type, TOPIC_QOS_DEFAULT);
  if (!t) throw std::runtime_error("cannot create DDS topic " + name);
  topics_[name] = t;
  return t;
}

std::string sample_topic(const std::string& uav) { return "wingman/sample/" + uav; }

DataWriter* Dds::writer(const std::string& topic_name, const std::string& type,
                        const DataWriterQos& q, DataWriterListener* l) {
  // A writer's listener is told of matches only: that is all a waiter waits for on a writer.
  DataWriter* w = publisher_->create_datawriter(topic(topic_name, type), q, l,
                                                l ? StatusMask::publication_matched() : StatusMask::all());
  if (!w) throw std::runtime_error("cannot create the DDS writer of " + topic_name);
  return w;
}

DataReader* Dds::reader(const std::string& topic_name, const std::string& type,
                        const DataReaderQos& q, DataReaderListener* l) {
  DataReader* r = subscriber_->create_datareader(topic(topic_name, type), q, l);
  if (!r) throw std::runtime_error("cannot create the DDS reader of " + topic_name);
  return r;
}

namespace {
template <class Qos>
Qos with(void (*policy)(Qos&), Qos q) {
  policy(q);
  return q;
}
}  // namespace

DataWriter* Dds::sample_writer(const std::string& uav, Clock clock, DataWriterListener* l) {
  return writer(sample_topic(uav), "wingman::msg::UavSamples", stream_writer_qos(clock, Stream::kSamples), l);
}
DataReader* Dds::sample_reader(const std::string& uav, Clock clock, DataReaderListener* l) {
  return reader(sample_topic(uav), "wingman::msg::UavSamples", stream_reader_qos(clock, Stream::kSamples), l);
}
std::string record_topic(const std::string& uav) { return "wingman/record/" + uav; }

DataWriter* Dds::record_writer(const std::string& uav, Clock clock, DataWriterListener* l) {
  return writer(record_topic(uav), "wingman::msg::UavRecords", stream_writer_qos(clock, Stream::kRecords), l);
}
DataReader* Dds::record_reader(const std::string& uav, Clock clock, DataReaderListener* l) {
  return reader(record_topic(uav), "wingman::msg::UavRecords", stream_reader_qos(clock, Stream::kRecords), l);
}
std::string status_topic(const std::string& uav) {
  return uav.empty() ? "wingman/status" : "wingman/status/" + uav;
}
DataWriter* Dds::status_writer(const std::string& uav) {
  DataWriterQos q = with(status_qos<DataWriterQos>, DATAWRITER_QOS_DEFAULT);
  fast_heartbeat(q);
  return writer(status_topic(uav), "wingman::msg::AgentStatus", q);
}
DataReader* Dds::status_reader(const std::string& uav, DataReaderListener* l) {
  return reader(status_topic(uav), "wingman::msg::AgentStatus",
                with(status_qos<DataReaderQos>, DATAREADER_QOS_DEFAULT), l);
}
DataWriter* Dds::control_writer() {
  return writer("wingman/control", "wingman::msg::RunControl",
                with(control_qos<DataWriterQos>, DATAWRITER_QOS_DEFAULT));
}
DataReader* Dds::control_reader(DataReaderListener* l) {
  return reader("wingman/control", "wingman::msg::RunControl",
                with(control_qos<DataReaderQos>, DATAREADER_QOS_DEFAULT), l);
}
std::string consumed_topic(const std::string& uav, const std::string& reader) {
  return "wingman/consumed/" + uav + (reader == kMonitorReader ? "" : "/" + reader);
}

DataWriter* Dds::consumed_writer(const std::string& uav, const std::string& who) {
  // A lost credit holds its producer back until it is repaired: the streams' 100 ms heartbeat,
  // not Fast DDS's 3 s (chain5_delay through 1 % loss: 1.4 - 12.3 s with 3 s, 1.2 - 2.4 s now).
  DataWriterQos q = with(consumed_qos<DataWriterQos>, DATAWRITER_QOS_DEFAULT);
  q.reliable_writer_qos().times.heartbeatPeriod = kStreamHeartbeat;
  return writer(consumed_topic(uav, who), "wingman::msg::Consumed", q);
}
DataReader* Dds::consumed_reader(const std::string& uav, const std::string& who,
                                 DataReaderListener* l) {
  return reader(consumed_topic(uav, who), "wingman::msg::Consumed",
                with(consumed_qos<DataReaderQos>, DATAREADER_QOS_DEFAULT), l);
}

void publish_consumed(dds::DataWriter* w, const std::string& reader, const std::string& uav,
                      std::int64_t step) {
  if (!w) return;
  msg::Consumed c;
  c.reader(reader);
  c.uav(uav);
  c.step(step);
  w->write(&c);
}

void CreditReporter::hello() {
  if (!w_ || hello_ || credited_ >= 0) return;
  publish_consumed(w_, reader_, uav_, -1);
  hello_ = true;
}

void CreditReporter::taken(std::int64_t through, std::size_t batch) {
  if (!w_ || through <= credited_) return;
  const auto half = static_cast<std::int64_t>(kLockstepWindow / 2 * std::max<std::size_t>(batch, 1));
  if (through - credited_ < half && through < last_step_) return;
  publish_consumed(w_, reader_, uav_, through);
  credited_ = through;
}

void CreditReporter::finish(std::int64_t through) {
  if (!w_ || through <= credited_) return;
  publish_consumed(w_, reader_, uav_, through);
  credited_ = through;
}

// The IDL bounds `values` to 20480 doubles: a full batch of the largest airframe the scenario
// loader accepts (kMaxChannels channels of kMaxStates states and kMaxInputs inputs) fits.
static_assert(kMaxBatch * (1 + core::kMaxChannels * (core::kMaxStates + core::kMaxInputs + 1)) <= kMaxValues,
              "a full batch must fit UavSamples::values");

SampleCodec::SampleCodec(const scenario::Scenario& s) {
  for (const auto& m : s.airframes.at(s.uavs.front().airframe)) {
    nx_ += m.n();
    nu_ += m.p();
    ++nc_;
  }
  stride_ = static_cast<std::uint16_t>(1 + nx_ + nu_ + nc_);
}

std::size_t SampleCodec::max_batch(std::int64_t record_every) const {
  const auto by_records = (kMaxRecordSteps - 1) * static_cast<std::size_t>(std::max<std::int64_t>(record_every, 1));
  return std::max<std::size_t>(1, std::min(kMaxValues / stride_, by_records));
}

std::size_t lockstep_batch(const SampleCodec& codec, std::int64_t record_every, std::size_t requested) {
  const std::size_t most = codec.max_batch(record_every);
  if (requested > most)
    throw std::invalid_argument("--batch " + std::to_string(requested) + ": at most " + std::to_string(most) +
                                " steps of this scenario fit one message");
  return requested ? requested : most;
}

void SampleCodec::append(const core::Sample& in, std::vector<double>& v) const {
  v.push_back(in.t);
  v.insert(v.end(), in.x.data(), in.x.data() + in.x.size());
  v.insert(v.end(), in.u.data(), in.u.data() + in.u.size());
  v.insert(v.end(), in.gain_norm.data(), in.gain_norm.data() + in.gain_norm.size());
}

void SampleCodec::read(const std::vector<double>& v, std::size_t i, std::int64_t step,
                       core::Sample& out) const {
  if ((i + 1) * stride_ > v.size())
    throw std::invalid_argument("sample of step " + std::to_string(step) + " is missing from its message");
  const double* p = v.data() + i * stride_;
  out.step = step;
  out.t = p[0];
  out.x = Eigen::Map<const core::VectorXd>(p + 1, nx_);
  out.u = Eigen::Map<const core::VectorXd>(p + 1 + nx_, nu_);
  out.gain_norm = Eigen::Map<const core::VectorXd>(p + 1 + nx_ + nu_, nc_);
}

std::size_t SampleCodec::check(const std::string& who, std::uint16_t stride,
                               const std::vector<double>& values,
                               std::optional<std::size_t> steps) const {
  if (stride != stride_)
    throw std::invalid_argument(who + " sent " + std::to_string(stride) +
                                " values per step, expected " + std::to_string(stride_) +
                                " (1 + states + inputs + channels of the scenario's airframe)");
  if (values.size() % stride_ != 0 || (steps && values.size() != *steps * stride_))
    throw std::invalid_argument(who + " sent " + std::to_string(values.size()) +
                                " values, not whole steps of " + std::to_string(stride_));
  return values.size() / stride_;
}

void publish_status(dds::DataWriter* w, const std::string& uav, msg::AgentState state,
                    std::int64_t step, const std::string& reason) {
  if (!w) return;
  msg::AgentStatus s;
  s.uav(uav);
  s.state(state);
  s.step(step);
  s.reason(reason.substr(0, 500));
  w->write(&s);
}

void publish_control(dds::DataWriter* w, msg::RunCommand c, const std::string& reason,
                     const std::string& uav) {
  if (!w) return;
  msg::RunControl m;
  m.command(c);
  m.reason(reason.substr(0, 500));
  m.uav(uav.substr(0, 32));
  w->write(&m);
}

std::string to_string(msg::AgentState s) {
  switch (s) {
    case msg::AGENT_STARTING: return "starting";
    case msg::AGENT_READY: return "ready";
    case msg::AGENT_RUNNING: return "running";
    case msg::AGENT_DONE: return "done";
    case msg::AGENT_FAILED: return "failed";
    case msg::AGENT_LOST: return "lost";
  }
  return "?";
}

void warm_up_for_forks() {
  DomainParticipantFactory::get_instance()->load_profiles();
  eprosima::fastrtps::types::TypeObjectFactory::get_instance();
}

void leave_process(int code) {
  eprosima::fastdds::dds::Log::Flush();
  spdlog::shutdown();
  std::cout.flush();
  std::cerr.flush();
  std::fflush(nullptr);
  std::_Exit(code);
}

}  // namespace wingman::agents
