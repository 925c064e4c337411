#include "wingman/transport/participant.h"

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

#include "wingman/protocol/codec.h"
#include "wingman/protocol/topics.h"
#include "wingman/protocol/type_support.h"
#include "wingman/security/security.h"
#include "wingman/topology/formation.h"
#include "wingman/transport/datagram.h"

namespace wingman::transport {

using namespace eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;


namespace {

// ---- every QoS choice of wingman ---------------------------------------------------------
//
// Samples, lockstep: flow control is the application's own (credits, kLockstepWindow in protocol/codec.h):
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
/// Sample and record writers: a lost datagram is repaired after at most this long. Not shorter:
/// each heartbeat wakes the event thread of every agent to heartbeat a monitor slow to
/// acknowledge, a cost that grows with the run's wall time (docs/performance.md#idle-wake-ups).
const eprosima::fastrtps::Duration_t kStreamHeartbeat{0, 100000000};  // 100 ms
// Samples, realtime: BEST_EFFORT + KEEP_LAST: a follower plays its leader's samples back
// through its jitter buffer (reference.h), so a lost message leaves the one before it in use; no
// acknowledgments or heartbeats (half the messages of RELIABLE, which matters at 100 agents
// x 100 Hz), and a writer never blocks. Records, realtime: RELIABLE + KEEP_LAST (they are the
// trajectory; the monitor holds the last sample over a gap if it ever falls that far behind,
// and says so).
constexpr int kRealtimeDepth = 256;
// The reader keeps the last 32 messages (320 ms at 100 Hz) until the follower takes them: a
// follower that falls behind still finds the steps its playout needs (with a shallow history an
// overloaded run loses whole stretches of steps, and the reference jumps over them;
// docs/performance.md#realtime-jitter-buffer).
constexpr int kRealtimeSampleDepth = 32;
// Status and control: RELIABLE + TRANSIENT_LOCAL, KEEP_LAST: a late joiner sees each agent's
// last status and the last commands.
constexpr int kControlDepth = 4;
/// Discovery Server sync period (clients: how often they announce themselves until the server
/// has them; the server: how soon it runs again while what it relayed is not acknowledged).
/// Fast DDS's default (450 ms) makes every agent wait about that long between its DDS entities
/// and READY (docs/performance.md#discovery-server-sync-period).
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
/// drops the statuses of the 11th UAV on ("History has reached the maximum number of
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
  // removal: with some 50 processes on two cores a monitor can abort in
  // PDP::check_remote_participant_liveliness ("GUID_t::unknown() != remote_participant->m_guid")
  // while the agents leave, with a 3 s lease as with a 10 s one. Liveness comes from
  // the application instead (the advice for 2.9 anyway): the launcher reaps its agents
  // and names the one that died; every agent and the monitor fail after --stall-timeout without
  // progress; a participant that leaves cleanly is still removed at once.
  q.wire_protocol().builtin.discovery_config.leaseDuration = eprosima::fastrtps::c_TimeInfinite;
  q.wire_protocol().builtin.discovery_config.leaseDuration_announcementperiod = Duration_t(5, 0);
  q.wire_protocol().participant_id = o.participant_id;
  // A prefix the launcher chose, so that the agents know whose control messages to obey
  // (DdsOptions::control_from); with security Fast DDS derives the prefix from the certificate.
  if (!o.guid_prefix.empty() && o.security_dir.empty()) {
    const GuidPrefix p = parse_guid_prefix(o.guid_prefix, "--guid-prefix");
    std::copy(p.begin(), p.end(), q.wire_protocol().prefix.value);
  }
  // Send buffers on demand: by default a participant allocates and zeroes one 64 KiB buffer per
  // thread that may send (3 plus one per receiving thread) when it is created, a large part of
  // its creation's CPU (docs/performance.md#fork-server); one is enough to start with.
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
    // the next periodic one: every second here, not every 5 s, which on a loaded host would
    // hold a pair's start back by seconds (docs/performance.md#discovery-static-or-server).
    // In the first second one every 20 ms: an announcement sent before the peer's socket was
    // open is repeated 20 ms later, not 100 ms (docs/performance.md#start-up-latency). Unicast
    // to the participant's own peers (its degree; N for the monitor and the launcher), so cheap.
    b.discovery_config.leaseDuration_announcementperiod = Duration_t(1, 0);
    b.discovery_config.initial_announcements.count = 50;
    b.discovery_config.initial_announcements.period = Duration_t(0, 20'000'000);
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
    const ServerAddress a = parse_server_address(o.discovery_server, "--discovery-server", o.resolve_timeout);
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
    // one sends a client multicast, and Fast DDS's default multicast locator costs every
    // participant a socket, a group membership and a receive thread. Without one, Fast DDS's
    // defaults, which move to a free port when the default one is taken.
    if (o.participant_id >= 0) unicast_metatraffic_only(q);
  }
  if (o.transport == Transport::kUdp) {
    q.transport().use_builtin_transports = false;
    auto udp = std::make_shared<eprosima::fastdds::rtps::UDPv4TransportDescriptor>();
    // 1 MiB socket receive buffers (the kernel caps them at net.core.rmem_max, silently; Fast
    // DDS otherwise takes the system's default, 208 KiB on Debian): at start-up every participant
    // of a large formation receives a burst of discovery data at once, and what overflows the
    // buffer waits for a resend (docs/performance.md#receive-buffers).
    udp->receiveBufferSize = kReceiveBuffer;
    // Static discovery across hosts: datagrams that fit the route's MTU, so Fast DDS fragments
    // a larger message itself and a lost packet costs one fragment's repair, not the whole
    // datagram's (datagram.h; docs/performance.md#real-links). Otherwise 64 KB datagrams.
    udp->maxMessageSize = datagram_size(o);
    q.transport().user_transports.push_back(udp);
  }
  return q;
}

}  // namespace

std::string discovery_server_xml() {
  return "<?xml version=\"1.0\" encoding=\"UTF-8\" ?>\n"
         "<!-- written by wingman run for its fast-discovery-server (-x): wingman's receive buffers\n"
         "     and Discovery Server sync period (transport/src/participant.cpp) -->\n"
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
  using protocol::SafeType;  // fastddsgen's type support, guarded for network bytes and threads
  for (TypeSupport t : {TypeSupport(new SafeType<msg::UavSamplesPubSubType>()),
                        TypeSupport(new SafeType<msg::UavRecordsPubSubType>()),
                        TypeSupport(new SafeType<msg::AgentStatusPubSubType>()),
                        TypeSupport(new SafeType<msg::RunControlPubSubType>()),
                        TypeSupport(new SafeType<msg::ConsumedPubSubType>())})
    t.register_type(participant_);
  PublisherQos pq = PUBLISHER_QOS_DEFAULT;
  pq.partition().push_back(protocol::partition(options.run).c_str());
  SubscriberQos sq = SUBSCRIBER_QOS_DEFAULT;
  sq.partition().push_back(protocol::partition(options.run).c_str());
  publisher_ = participant_->create_publisher(pq);
  subscriber_ = participant_->create_subscriber(sq);
  if (!publisher_ || !subscriber_) throw std::runtime_error("cannot create DDS publisher/subscriber");
}

std::string Dds::guid_prefix() const {
  GuidPrefix p;
  const auto& v = participant_->guid().guidPrefix.value;
  std::copy(std::begin(v), std::end(v), p.begin());
  return format_guid_prefix(p);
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

void Dds::delete_reader(DataReader* r) {
  if (r && subscriber_->delete_datareader(r) != ReturnCode_t::RETCODE_OK)
    throw std::runtime_error("cannot delete the DDS reader of " + r->get_topicdescription()->get_name());
}

namespace {
template <class Qos>
Qos with(void (*policy)(Qos&), Qos q) {
  policy(q);
  return q;
}
}  // namespace

DataWriter* Dds::sample_writer(const std::string& uav, Clock clock, DataWriterListener* l) {
  return writer(protocol::sample_topic(uav), protocol::kSamplesType, stream_writer_qos(clock, Stream::kSamples), l);
}
DataReader* Dds::sample_reader(const std::string& uav, Clock clock, DataReaderListener* l) {
  return reader(protocol::sample_topic(uav), protocol::kSamplesType, stream_reader_qos(clock, Stream::kSamples), l);
}

DataWriter* Dds::record_writer(const std::string& uav, Clock clock, DataWriterListener* l) {
  return writer(protocol::record_topic(uav), protocol::kRecordsType, stream_writer_qos(clock, Stream::kRecords), l);
}
DataReader* Dds::record_reader(const std::string& uav, Clock clock, DataReaderListener* l, Reading how) {
  DataReaderQos q = stream_reader_qos(clock, Stream::kRecords);
  if (how == Reading::kBestEffort) {
    // An attached monitor (docs/distributed.md#attaching-a-monitor): a writer keeps nothing for
    // a best-effort reader and waits for no acknowledgment of it, so a lockstep KEEP_ALL writer
    // never fills its history for a reader that is slow, stopped or dead (the participant lease
    // is infinite: a dead one stays matched), and an agent's DONE never waits for it.
    q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
    q.history().kind = KEEP_LAST_HISTORY_QOS;
    q.history().depth = kRealtimeDepth;
    q.resource_limits() = ResourceLimitsQosPolicy();
  }
  return reader(protocol::record_topic(uav), protocol::kRecordsType, q, l);
}
DataWriter* Dds::status_writer(const std::string& uav) {
  DataWriterQos q = with(status_qos<DataWriterQos>, DATAWRITER_QOS_DEFAULT);
  fast_heartbeat(q);
  return writer(protocol::status_topic(uav), protocol::kStatusType, q);
}
DataReader* Dds::status_reader(const std::string& uav, DataReaderListener* l, Reading how) {
  DataReaderQos q = with(status_qos<DataReaderQos>, DATAREADER_QOS_DEFAULT);
  // Best effort: an agent's DONE waits for its status to be acknowledged; a late joiner still
  // gets the last statuses (TRANSIENT_LOCAL).
  if (how == Reading::kBestEffort) q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;
  return reader(protocol::status_topic(uav), protocol::kStatusType, q, l);
}
DataWriter* Dds::control_writer() {
  return writer(protocol::control_topic(), protocol::kControlType,
                with(control_qos<DataWriterQos>, DATAWRITER_QOS_DEFAULT));
}
DataReader* Dds::control_reader(DataReaderListener* l, Reading how) {
  DataReaderQos q = with(control_qos<DataReaderQos>, DATAREADER_QOS_DEFAULT);
  if (how == Reading::kBestEffort) q.reliability().kind = BEST_EFFORT_RELIABILITY_QOS;  // see status_reader
  return reader(protocol::control_topic(), protocol::kControlType, q, l);
}

DataWriter* Dds::consumed_writer(const std::string& uav, const std::string& who) {
  // A lost credit holds its producer back until it is repaired: the streams' 100 ms heartbeat,
  // not Fast DDS's 3 s (docs/performance.md#lockstep-deadlock-on-a-late-repair).
  DataWriterQos q = with(consumed_qos<DataWriterQos>, DATAWRITER_QOS_DEFAULT);
  q.reliable_writer_qos().times.heartbeatPeriod = kStreamHeartbeat;
  return writer(protocol::consumed_topic(uav, who), protocol::kConsumedType, q);
}
DataReader* Dds::consumed_reader(const std::string& uav, const std::string& who,
                                 DataReaderListener* l) {
  return reader(protocol::consumed_topic(uav, who), protocol::kConsumedType,
                with(consumed_qos<DataReaderQos>, DATAREADER_QOS_DEFAULT), l);
}


void publish_status(dds::DataWriter* w, const std::string& uav, msg::AgentState state,
                    std::int64_t step, const std::string& reason) {
  if (!w) return;
  msg::AgentStatus s;
  s.uav(uav);
  s.state(state);
  s.step(step);
  s.reason(reason.substr(0, protocol::kMaxReasonLength));
  w->write(&s);
}

void publish_control(dds::DataWriter* w, msg::RunCommand c, const std::string& reason,
                     const std::string& uav, const std::string& to, std::int64_t step) {
  if (!w) return;
  msg::RunControl m;
  m.command(c);
  m.reason(reason.substr(0, protocol::kMaxReasonLength));
  m.uav(uav.substr(0, protocol::kMaxIdLength));
  m.to(to.substr(0, protocol::kMaxIdLength));
  m.step(step);
  w->write(&m);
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

}  // namespace wingman::transport
