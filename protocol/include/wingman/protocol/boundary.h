// wingman/protocol/boundary.h: every message that comes off a wingman topic is checked here before
// it touches a controller, a credit or a record ("the boundary"), with or without DDS-Security.
//
// What is checked (docs/security.md#at-the-boundary lists it for users):
//   samples  (wingman/sample/<uav>)  the key is the topic's UAV; stride and size are the
//            scenario's; whole steps, at most kMaxValues values; every value finite and |v| <= kMaxMagnitude; each
//            step's t is exactly step * dt; steps within 0..steps; in lockstep the first step is
//            the next one expected, in realtime never one already passed nor more than
//            kMaxAhead steps beyond the reader's own;
//   records  (wingman/record/<uav>)  the same for the values (at most kMaxRecordSteps steps and
//            kMaxEvents events, the IDL's bounds), steps increasing and recorded ones,
//            `through` and `last_outside` consistent with them; each event a known kind (lost,
//            cut, restored, switch) at a step 0..through + 1, naming known UAVs (a switch names
//            the one it switched to), its cause free of control characters; `leader` empty or a known UAV
//            other than the sender; no_reference_steps 0..through + 1;
//   status   (wingman/status/<uav>)  the key is the topic's UAV, a known state, step -1..steps;
//   control  from the run's own launcher or monitor when the launcher announced them (its writer's
//            participant GUID prefix is one of DdsOptions::control_from), whatever the command;
//            a known command; RUN_LOST names a UAV of the topology;
//   credits  (wingman/consumed/...)  both keys are the topic's, step -1..steps.
// A message that fails is dropped, counted, and logged once per sender, topic and kind of fault, with
// the sending participant's GUID (the writer GUID's prefix). It never reaches the MRAC, so it can
// never turn into a "closed loop diverged" error.
//
// Topics only one process may write (a UAV's samples, records, status and credits) keep to one
// writer: the first whose message passes the checks. Messages of any other writer are dropped,
// and the second writer is reported once, naming both GUIDs. Without DDS-Security that is all a
// reader can do: a stranger whose well-formed messages come first cannot be told from the UAV.
// With --security, a stranger is never matched and a credentialed process can write only its own
// topics.
#pragma once

#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/rtps/common/Guid.h>

#include <cstdint>
#include <map>
#include <set>
#include <string>
#include <tuple>
#include <vector>

#include "wingman/protocol/codec.h"
#include "wingman/topology/formation.h"

namespace wingman::protocol {

namespace dds = eprosima::fastdds::dds;

/// Largest magnitude accepted in a sample or record (SI units, rad): a flying UAV's states and
/// inputs are many orders of magnitude below it; 1e300 is not a flight.
inline constexpr double kMaxMagnitude = 1e6;
/// Realtime: how many steps a leader's sample may be ahead of the reader's own step.
inline constexpr std::int64_t kMaxAhead = static_cast<std::int64_t>(kLockstepWindow * kMaxBatch);

/// Why a message was refused: a short kind ("stride", "non-finite", ...) and the details.
/// An empty kind means the message passed.
struct Verdict {
  std::string kind;
  std::string detail;
  explicit operator bool() const { return !kind.empty(); }
};

/// What a reader knows to check a message against.
struct Expect {
  const SampleCodec* codec = nullptr;
  double dt = 0;           ///< [s]
  std::int64_t steps = 0;  ///< the last step of the run
  /// The topology, for the UAV ids a record names (events, leader); null: not checked.
  const topology::Formation* formation = nullptr;
};

/// Content checks (no sequence, no writer): Verdict{} when the message is acceptable.
Verdict check_samples(const msg::UavSamples& m, const std::string& uav, const Expect& e);
Verdict check_records(const msg::UavRecords& m, const std::string& uav, const Expect& e,
                      std::int64_t record_every);
Verdict check_status(const msg::AgentStatus& m, const std::string& uav, std::int64_t steps);
/// `formation`: the UAV a RUN_LOST names must be in it (or be "monitor", kMonitorReader: the
/// launcher's notice that the run's monitor died); a RUN_SWITCH names a follower and another
/// UAV of it (any step >= 0: the run's length is the receiver's to judge).
Verdict check_control(const msg::RunControl& m, const topology::Formation& formation);
/// Control keyed on the sender: Verdict{} when `writer`'s participant (its GUID prefix,
/// participant_of's text) is one of `run_writers`, the run's launcher and monitor, or when
/// `run_writers` is empty (no one announced them: a run started by hand). Any command alike; the
/// verdict's kind names the command ("stranger STOP"), so that each one tried is logged.
Verdict check_control_sender(const eprosima::fastrtps::rtps::GUID_t& writer, const msg::RunControl& m,
                             const std::vector<std::string>& run_writers);
Verdict check_consumed(const msg::Consumed& m, const std::string& reader, const std::string& uav,
                       std::int64_t steps);

/// "01.0f.3a.1b.c2.00.00.00.01.00.00.00" style text of the participant that wrote a sample.
std::string participant_of(const eprosima::fastrtps::rtps::GUID_t& writer);

/// One process's boundary: counts and logs what it drops, and keeps single-writer topics to one
/// writer. Not thread-safe: used from the thread that takes the samples.
class Boundary {
 public:
  /// Drops a message: counts it; logs (warn) the first of each kind from each sender on each topic.
  void reject(const std::string& topic, const dds::SampleInfo& info, const Verdict& why);
  /// Single-writer topic: whether `info`'s writer is the topic's writer (the first one accepted;
  /// call accept() once a message of it passed every check). A message of any other writer is
  /// rejected here, and the second writer reported (error) once, naming both participants.
  bool from_writer(const std::string& topic, const dds::SampleInfo& info);
  /// The message passed: its writer becomes the topic's writer when it has none.
  void accept(const std::string& topic, const dds::SampleInfo& info);
  /// Whose control messages are taken (GUID prefixes in participant_of's text: the run's launcher
  /// and monitor); empty, the default: anyone's.
  void control_from(std::vector<std::string> run_writers) { control_from_ = std::move(run_writers); }
  /// Whether a control message comes from the run (check_control_sender); one that does not is
  /// rejected here ("stranger STOP", ...): counted, and its sender named once per command.
  bool from_run(const msg::RunControl& m, const dds::SampleInfo& info);
  /// Reports (once per topic) a reader with more matched writers than the one allowed.
  void check_matched(const std::string& topic, dds::DataReader* r);

  std::int64_t dropped() const { return dropped_; }
  /// "dropped 5 messages: 2 non-finite, 3 sequence; senders: 01.0f..." (empty when none).
  std::string summary() const;

 private:
  std::map<std::string, eprosima::fastrtps::rtps::GUID_t> writer_;  ///< topic -> its writer
  std::set<std::string> reported_;          ///< topics whose second writer's messages were reported
  std::set<std::string> reported_matched_;  ///< topics whose extra matched writers were reported
  std::set<std::tuple<std::string, std::string, std::string>> logged_;  ///< (sender, topic, kind)
  std::map<std::string, std::int64_t> by_kind_;
  std::set<std::string> senders_;
  std::vector<std::string> control_from_;  ///< the run's control writers; empty: anyone
  std::int64_t dropped_ = 0;
};

}  // namespace wingman::protocol
