// wingman/transport/participant.h: one participant per process, its publisher and subscriber in
// the run's partition, the writers and readers of wingman's topics, and every QoS choice in one
// place (participant.cpp). Topic names come from protocol/topics.h.
#pragma once

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/DataWriterListener.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/DataReaderListener.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>

#include <cstdint>
#include <map>
#include <memory>
#include <string>

#include "wingman/transport/discovery.h"
#include "wingmanPubSubTypes.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

/// How a run advances: lockstep (every step of every leader, in order: deterministic) or
/// realtime (paced by the wall clock). The QoS of the data streams differs between them.
enum class Clock { kLockstep, kRealtime };

/// How a reader reads: reliably (the run's own processes), or best effort (a monitor attached to
/// a running formation, which no writer may wait for: docs/distributed.md#attaching-a-monitor).
enum class Reading { kReliable, kBestEffort };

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
  dds::DataReader* record_reader(const std::string& uav, Clock clock, dds::DataReaderListener* l,
                                 Reading how = Reading::kReliable);
  /// `uav`'s status topic (wingman/status/<uav>); empty `uav`: the monitor's (wingman/status).
  dds::DataWriter* status_writer(const std::string& uav);
  dds::DataReader* status_reader(const std::string& uav, dds::DataReaderListener* l,
                                 Reading how = Reading::kReliable);
  dds::DataWriter* control_writer();
  dds::DataReader* control_reader(dds::DataReaderListener* l, Reading how = Reading::kReliable);
  /// Credits of `reader` (a follower's id, or kMonitorReader) for `uav`'s samples: written by
  /// that reader, read by `uav`'s agent only.
  dds::DataWriter* consumed_writer(const std::string& uav, const std::string& who);
  dds::DataReader* consumed_reader(const std::string& uav, const std::string& who,
                                   dds::DataReaderListener* l);

  /// Deletes a reader this participant created (its writers unmatch it at once).
  void delete_reader(dds::DataReader* r);

  const DdsOptions& options() const { return options_; }
  /// This participant's GUID prefix (format_guid_prefix).
  std::string guid_prefix() const;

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

/// The Fast DDS XML profile `wingman run` gives the fast-discovery-server it starts (-x): UDPv4
/// with wingman's receive buffers, and the sync period its agents use as clients.
std::string discovery_server_xml();

/// In a fork server (util/fork_server.h), before it forks: builds what every participant of the
/// process would otherwise build on first use (Fast DDS's XML profiles and its TypeObjectFactory),
/// so that each forked agent inherits it (docs/performance.md#fork-server). Starts no
/// thread (the server checks).
void warm_up_for_forks();

/// Ends the process with `code` once its participants are deleted: flushes Fast DDS's log,
/// spdlog, stdout and stderr, then _exit, skipping static destructors. Returning from main runs
/// Fast DDS's DomainParticipantFactory destructor, whose RTPSDomain::stopAll() sleeps 100 ms in
/// every process, and the end of a run waits for the agents, then the monitor, then the launcher
/// (docs/performance.md#leaving-without-the-exit-sleep). Call it only where nothing else is left
/// to close.
[[noreturn]] void leave_process(int code);

/// Publishes an AgentStatus (best effort: logs nothing, never throws).
void publish_status(dds::DataWriter* w, const std::string& uav, msg::AgentState state,
                    std::int64_t step, const std::string& reason = "");
/// RUN_LOST names the UAV in `uav`; RUN_SWITCH the follower in `uav`, its new leader in `to`
/// and the step it takes effect at in `step`.
void publish_control(dds::DataWriter* w, msg::RunCommand c, const std::string& reason = "",
                     const std::string& uav = "", const std::string& to = "",
                     std::int64_t step = 0);

}  // namespace wingman::transport
