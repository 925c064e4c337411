// wingman/agents/dds.h: wingman's DDS layer: one participant per process, the topics, and every
// QoS choice in one place (dds.cpp; README.md, "DDS topics", documents them).
//
// Topics (types from idl/wingman.idl), all in the DDS partition "wingman/<run id>" so that runs
// sharing a domain never mix:
//   wingman/sample/<uav>   UavSamples   every step of that UAV, written by its agent when it has
//                                       followers; read by them (a follower reads only its
//                                       nominal leader's)
//   wingman/record/<uav>   UavRecords   that UAV's recorded steps and its own tracking: written by
//                                       its agent, read by the monitor
//   wingman/status/<uav>   AgentStatus  that UAV's state (key uav, the topic's UAV): written by its
//                                       agent, read by the monitor
//   wingman/status         AgentStatus  the monitor's own state (key "monitor")
//   wingman/control        RunControl   START / STOP from the monitor and the launcher
//   wingman/consumed/<uav>           Consumed  lockstep credits for that UAV's samples, from the
//   wingman/consumed/<uav>/<reader>            monitor and from each follower <reader>; read by
//                                              that UAV's agent only (O(readers), not O(N^2))
// One writer per topic, except control: every topic but control has exactly one process that may
// write it, so DDS-Security permissions (security.h) can say who, and a reader can tell a second
// writer (boundary.h).
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <map>
#include <memory>
#include <mutex>
#include <optional>
#include <set>
#include <vector>
#include <string>

#include "wingman/core/uav.h"
#include "wingman/scenario/scenario.h"
#include "wingman/topology/formation.h"
#include "wingmanPubSubTypes.h"

namespace wingman::agents {

namespace dds = eprosima::fastdds::dds;

enum class Clock { kLockstep, kRealtime };

/// How a participant finds the others (README, "Discovery").
enum class Discovery {
  /// SPDP over multicast (239.255.0.1, port 7400 + 250 D): every participant of the domain meets
  /// every other, O(N^2) for the formation.
  kSimple,
  /// A Fast DDS Discovery Server (DdsOptions::discovery_server): one central process.
  kServer,
  /// Discovery from the topology: unicast announcements to exactly the participants this one
  /// must meet (DdsOptions::peers: leader, backups, followers, the monitor, the launcher; the
  /// monitor and the launcher meet every UAV), at the ports their participant ids give; no
  /// multicast at all.
  kStatic,
};

/// A participant to meet by unicast (static discovery).
struct Peer {
  std::string name;        ///< UAV id, "monitor" or "launcher"
  std::string ip;          ///< its IPv4 address
  int participant_id = 0;  ///< it listens on 7410 + 250 D + 2 id (discovery) and the next port
};

struct DdsOptions {
  int domain = 0;             ///< DDS domain id (0..232)
  std::string run;            ///< run id: the partition "wingman/<run>"
  /// "udp" (UDPv4 only, the default) or "shm" (Fast DDS's built-in transports: shared memory
  /// between participants on one host, UDPv4 otherwise). UDP is the default because it measured
  /// cheaper here at every size (BENCHMARKS.md, "Transport"): with both, 100 realtime agents
  /// spent 1.84 CPU s each against 1.39 s, and lagged 42 ms at p99 against 11 ms.
  std::string transport = "udp";
  Discovery discovery = Discovery::kSimple;
  /// kServer: "HOST:PORT" of a Fast DDS Discovery Server with server id 0 (`fastdds discovery
  /// -i 0`): this participant is its CLIENT and learns only of the participants it shares a topic
  /// with.
  std::string discovery_server;
  /// kStatic: where every participant of the run is, as `NAME=HOST[:ID]` items (NAME a UAV id,
  /// `monitor` or `launcher`; ID its participant id, default the launcher's numbering, see
  /// default_participant_id) separated by commas or white space, or `@FILE` holding them (one
  /// or more a line, `#` starts a comment). Empty: every process on this host (127.0.0.1) with
  /// the launcher's numbering.
  std::string hosts;
  /// kStatic: added to the launcher's numbering (default_participant_id), so that several runs
  /// on one host and domain use disjoint ids: `wingman run` claims a free block of ids.
  int id_base = 0;
  /// kStatic: the participants to meet (resolve_static_discovery fills it from the topology).
  std::vector<Peer> peers;
  /// RTPS participant id (its UDP ports are 7410 + 250 * domain + 2 * id and the next one);
  /// -1: Fast DDS picks the first free one. The launcher numbers its processes 0, 1, 2, ...
  int participant_id = -1;
  /// DDS-Security (security.h): the security folder (empty: no security) and this process's
  /// identity in it ("uav/<id>", "monitor", "launcher").
  std::string security_dir;
  std::string identity;
};

/// Refuses options Fast DDS 2.9 cannot combine (a Discovery Server with security). Throws
/// std::invalid_argument saying why and what works instead.
void check_dds_options(const DdsOptions& o);
/// "simple", "server", "static".
std::string to_string(Discovery d);

/// The launcher's numbering of a run's participants, which static discovery assumes when the
/// host map gives no id: 0 the launcher, 1 the monitor, 2 + k the UAV at position k of the
/// topological order. Throws std::invalid_argument for a name that is none of these.
int default_participant_id(const topology::Formation& f, const std::string& name);

/// Where each participant of a run is: its IPv4 address and participant id.
struct HostEntry {
  std::string ip;
  int participant_id = -1;  ///< -1: default_participant_id
};

/// Parses a DdsOptions::hosts map (empty text: an empty map). Throws std::invalid_argument
/// naming the bad item and what was expected.
std::map<std::string, HostEntry> parse_hosts(const std::string& text);

/// Static discovery for participant `self` (a UAV id, "monitor" or "launcher") of formation `f`:
/// sets o.peers to the participants it must meet (a UAV: its leader, backup leaders, followers,
/// the UAVs it is a backup leader of, the monitor and the launcher; the monitor: every UAV and
/// the launcher;
/// the launcher, which every agent also meets for its control messages: the monitor and every UAV)
/// and o.participant_id to its own id, from o.hosts (or this host and
/// the launcher's numbering when o.hosts is empty). A launcher missing from the map is no peer
/// (runs started by hand have none). Throws std::invalid_argument naming a UAV or the monitor
/// missing from the map, a name the topology does not know, two participants on one port, an
/// --participant-id that contradicts the map, or a port beyond 65535.
/// `also`: further UAVs it must meet (an agent: every UAV it may take samples from and every
/// UAV that may take samples from it, scenario::leader_candidates, beyond the topology's links).
void resolve_static_discovery(DdsOptions& o, const topology::Formation& f, const std::string& self,
                              const std::vector<std::string>& also = {});

/// `o` ready for participant `self`: with static discovery resolved, otherwise `o` unchanged.
DdsOptions for_participant(DdsOptions o, const topology::Formation& f, const std::string& self,
                           const std::vector<std::string>& also = {});

/// An IPv4 address and UDP port.
struct ServerAddress {
  std::string ip;  ///< dotted quad
  std::uint16_t port = 0;
};

/// Parses "HOST:PORT" (HOST an IPv4 address or a name resolved to one). Throws
/// std::invalid_argument naming `what` (e.g. "--discovery-server") and what was expected.
ServerAddress parse_server_address(const std::string& text, const std::string& what);

/// Wakes a waiting thread when DDS has data or matches change, on a reader or a writer it
/// listens to (DDS callbacks never throw). Waits on it can be long (kIdleWait): everything a
/// waiter waits for notifies it, and a timeout only bounds how late a signal or a deadline is
/// seen.
class Notifier : public dds::DataReaderListener, public dds::DataWriterListener {
 public:
  void on_data_available(dds::DataReader*) override { notify(); }
  void on_subscription_matched(dds::DataReader*, const dds::SubscriptionMatchedStatus&) override {
    notify();
  }
  void on_liveliness_changed(dds::DataReader*, const dds::LivelinessChangedStatus&) override {
    notify();
  }
  void on_publication_matched(dds::DataWriter*, const dds::PublicationMatchedStatus&) override {
    notify();
  }
  void notify();
  /// Waits until notified or `timeout` passes; returns whether it was notified.
  bool wait_for(std::chrono::milliseconds timeout);

 private:
  std::mutex m_;
  std::condition_variable cv_;
  bool pending_ = false;
};

/// The process's participant and wingman's topics. Throws std::runtime_error naming what failed.
class Dds {
 public:
  Dds(const DdsOptions& options, const std::string& participant_name);
  ~Dds();
  Dds(const Dds&) = delete;
  Dds& operator=(const Dds&) = delete;

  /// Writers take an optional listener (a Notifier: woken when readers match or leave).
  dds::DataWriter* sample_writer(const std::string& uav, Clock clock,
                                 dds::DataWriterListener* l = nullptr);
  dds::DataReader* sample_reader(const std::string& uav, Clock clock, dds::DataReaderListener* l);
  /// The record topic (same QoS as samples): what the monitor reads.
  dds::DataWriter* record_writer(const std::string& uav, Clock clock,
                                 dds::DataWriterListener* l = nullptr);
  dds::DataReader* record_reader(const std::string& uav, Clock clock, dds::DataReaderListener* l);
  /// `uav`'s status topic (wingman/status/<uav>); empty `uav`: the monitor's (wingman/status).
  dds::DataWriter* status_writer(const std::string& uav);
  dds::DataReader* status_reader(const std::string& uav, dds::DataReaderListener* l);
  dds::DataWriter* control_writer();
  dds::DataReader* control_reader(dds::DataReaderListener* l);
  /// Credits of `reader` (a follower's id, or kMonitorReader) for `uav`'s samples: written by
  /// that reader, read by `uav`'s agent only.
  dds::DataWriter* consumed_writer(const std::string& uav, const std::string& who);
  dds::DataReader* consumed_reader(const std::string& uav, const std::string& who,
                                   dds::DataReaderListener* l);

  const DdsOptions& options() const { return options_; }

  /// What discovery has told this participant about `topic` (e.g. wingman/sample/b2): whether
  /// the participant `participant_name` is known, and how many remote writers and readers of
  /// the topic were announced. For saying why a start hangs (PDP or EDP), not for decisions.
  std::string discovery_of(const std::string& participant_name, const std::string& topic) const;

 private:
  class DiscoveryRecord;
  dds::Topic* topic(const std::string& name, const std::string& type);
  dds::DataWriter* writer(const std::string& topic, const std::string& type,
                          const dds::DataWriterQos& q, dds::DataWriterListener* l = nullptr);
  dds::DataReader* reader(const std::string& topic, const std::string& type,
                          const dds::DataReaderQos& q, dds::DataReaderListener* l);

  DdsOptions options_;
  std::unique_ptr<DiscoveryRecord> record_;  ///< the participant's listener
  dds::DomainParticipant* participant_ = nullptr;
  dds::Publisher* publisher_ = nullptr;
  dds::Subscriber* subscriber_ = nullptr;
  std::map<std::string, dds::Topic*> topics_;
};

/// Doubles one UavSamples or UavRecords message holds (the IDL bound of `values`).
inline constexpr std::size_t kMaxValues = 20480;
/// Recorded steps one UavRecords message holds (the IDL bound of `steps`).
inline constexpr std::size_t kMaxRecordSteps = 256;
/// Steps per message that fit for every airframe the scenario loader accepts (realtime chunks
/// are at most this long). Lockstep batches default to SampleCodec::max_batch, which is larger
/// for smaller airframes (batching changes no value).
inline constexpr std::size_t kMaxBatch = 256;
/// Lockstep credit window, in messages: a UAV's agent publishes the message ending at step k
/// only when every reader of its samples has reported (wingman/consumed) taking step
/// k - kLockstepWindow * batch or later. Bounds memory per link to this many messages.
inline constexpr int kLockstepWindow = 8;

/// A reader's side of the lockstep credits for one UAV's samples. It reports how far it has
/// taken them once per half window (kLockstepWindow / 2 messages of the size just taken) and at
/// the last step, not after every message: a quarter of the credit traffic. It never stalls the
/// producer: a producer with batch B waits only while its next message would end more than
/// kLockstepWindow * B steps past the credit, i.e. while more than 7B steps it sent are
/// uncredited; a reader credits at 4B, so it has credited all it has taken by then.
/// Before its first credit a reader says hello (a credit of step -1) once its reader of the
/// samples has matched their writer: a producer writes nothing until every reader has, because
/// a VOLATILE sample written before the reader's side matched never reaches it (agents fly as
/// soon as they are ready, and a reader may match later than its writer does).
class CreditReporter {
 public:
  /// `w` null: no credits (realtime).
  CreditReporter(dds::DataWriter* w, std::string reader, std::string uav, std::int64_t last_step)
      : w_(w), reader_(std::move(reader)), uav_(std::move(uav)), last_step_(last_step) {}
  /// The reader's side has matched the writer: publishes step -1 (once, before any credit).
  void hello();
  /// The reader has taken every step up to `through`; the message it took held `batch` steps.
  void taken(std::int64_t through, std::size_t batch);
  /// The reader leaves (a lost UAV): credits everything it took, at once.
  void finish(std::int64_t through);

 private:
  dds::DataWriter* w_;
  std::string reader_, uav_;
  std::int64_t last_step_;
  std::int64_t credited_ = -1;
  bool hello_ = false;
};
/// A producer's value for a reader that has not said hello yet.
inline constexpr std::int64_t kNotMatched = -2;

/// Converts between core samples and the flat per-step blocks of the IDL messages (layout:
/// idl/wingman.idl); the one place that knows both.
class SampleCodec {
 public:
  explicit SampleCodec(const scenario::Scenario& s);
  /// Doubles per step: 1 + n_x + n_u + channels.
  std::uint16_t stride() const { return stride_; }
  /// The most steps one message can carry when every `record_every`-th step is recorded: as
  /// many as kMaxValues holds, and at most kMaxRecordSteps - 1 recorded steps among them (the
  /// last step is recorded too). 1462 for the Silver Fox at a 10-step record interval.
  std::size_t max_batch(std::int64_t record_every) const;
  /// Appends one step's block to `values`.
  void append(const core::Sample& in, std::vector<double>& values) const;
  /// Reads block `i` of `values` as step `step`. Throws std::invalid_argument when the block
  /// is not there.
  void read(const std::vector<double>& values, std::size_t i, std::int64_t step, core::Sample& out) const;
  /// Checks a message's layout: its stride is ours and `values` holds whole steps (`steps` of
  /// them when given). Throws std::invalid_argument naming `who` and what was wrong.
  std::size_t check(const std::string& who, std::uint16_t stride, const std::vector<double>& values,
                    std::optional<std::size_t> steps = {}) const;

 private:
  Eigen::Index nx_ = 0, nu_ = 0, nc_ = 0;
  std::uint16_t stride_ = 0;
};

/// The Fast DDS XML profile `wingman run` gives the fast-discovery-server it starts (-x): UDPv4
/// with wingman's receive buffers, and the sync period its agents use as clients.
std::string discovery_server_xml();

/// The lockstep batch for --batch `requested` (0: as many steps as one message holds). Throws
/// std::invalid_argument naming --batch when more steps are asked for than fit one message.
std::size_t lockstep_batch(const SampleCodec& codec, std::int64_t record_every, std::size_t requested);

/// "wingman/sample/<uav>".
std::string sample_topic(const std::string& uav);
/// "wingman/record/<uav>".
std::string record_topic(const std::string& uav);
/// The monitor's name as a credit reader (the Consumed key `reader`).
inline const std::string kMonitorReader = "monitor";
/// "wingman/consumed/<uav>" for the monitor's credits, "wingman/consumed/<uav>/<reader>" for a
/// follower's.
std::string consumed_topic(const std::string& uav, const std::string& reader);
/// "wingman/status/<uav>"; "wingman/status" (the monitor's) for an empty `uav`.
std::string status_topic(const std::string& uav);

/// In a fork server (util/fork_server.h), before it forks: builds what every participant of the
/// process would otherwise build on first use (Fast DDS's XML profiles and its TypeObjectFactory,
/// ~3 ms of CPU per agent on the 2-core VM), so that each forked agent inherits it. Starts no
/// thread (the server checks).
void warm_up_for_forks();

/// Ends the process with `code` once its participants are deleted: flushes Fast DDS's log,
/// spdlog, stdout and stderr, then _exit, skipping static destructors. Returning from main ran
/// Fast DDS's DomainParticipantFactory destructor, whose RTPSDomain::stopAll() sleeps 100 ms in
/// every process; the end of a run waits for the agents, then the monitor, then the launcher:
/// 0.2 - 0.3 s of a 0.56 s paper run. Call it only where nothing else is left to close.
[[noreturn]] void leave_process(int code);

/// Publishes an AgentStatus (best effort: logs nothing, never throws).
void publish_status(dds::DataWriter* w, const std::string& uav, msg::AgentState state,
                    std::int64_t step, const std::string& reason = "");
/// RUN_LOST names the UAV in `uav`.
void publish_control(dds::DataWriter* w, msg::RunCommand c, const std::string& reason = "",
                     const std::string& uav = "");
/// Reports that `reader` has taken `uav`'s samples up to and including `step`.
void publish_consumed(dds::DataWriter* w, const std::string& reader, const std::string& uav,
                      std::int64_t step);

std::string to_string(msg::AgentState s);

}  // namespace wingman::agents
