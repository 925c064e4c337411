// wingman/protocol/codec.h: the wire bounds of wingman's messages and the conversion between
// core samples and the flat per-step blocks of the IDL messages (layout: idl/wingman.idl).
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wingman/core/uav.h"
#include "wingman/scenario/scenario.h"
#include "wingman/topology/formation.h"
#include "wingmanPubSubTypes.h"

namespace wingman::protocol {

// The IDL's bounds (idl/wingman.idl's consts, which fastddsgen generates into wingman::msg).
/// Doubles one UavSamples or UavRecords message holds (the IDL bound of `values`).
inline constexpr std::size_t kMaxValues = msg::MAX_VALUES;
/// Recorded steps one UavRecords message holds (the IDL bound of `steps`).
inline constexpr std::size_t kMaxRecordSteps = msg::MAX_RECORD_STEPS;
/// Events one UavRecords message holds (the IDL bound of `events`).
inline constexpr std::size_t kMaxEvents = msg::MAX_EVENTS;
/// Characters of a UAV id in a message (`uav`, `reader`, `leader`, an event's `from` and `to`).
inline constexpr std::size_t kMaxIdLength = msg::MAX_ID_LENGTH;
/// Characters of a LinkEvent's `kind` and of its `cause`.
inline constexpr std::size_t kMaxKindLength = msg::MAX_KIND_LENGTH;
inline constexpr std::size_t kMaxCauseLength = msg::MAX_CAUSE_LENGTH;
/// Characters of an AgentStatus's or a RunControl's `reason`.
inline constexpr std::size_t kMaxReasonLength = msg::MAX_REASON_LENGTH;
static_assert(topology::kMaxIdLength <= kMaxIdLength,
              "a topology id must fit the IDL's id strings");
/// Steps per message that fit for every airframe the scenario loader accepts (realtime chunks
/// are at most this long). Lockstep batches default to SampleCodec::max_batch, which is larger
/// for smaller airframes (batching changes no value).
inline constexpr std::size_t kMaxBatch = 256;
/// Lockstep credit window, in full messages (SampleCodec::max_batch steps each): see
/// lockstep_window.
inline constexpr int kLockstepWindow = 8;
/// The most messages a lockstep window holds, whatever the batch (a bound on what is in flight
/// per link, far below the DDS history limits).
inline constexpr std::size_t kMaxWindowMessages = 512;
/// The lockstep credit window [steps] for messages of `batch` steps when a full one holds
/// `max_batch` (SampleCodec::max_batch): a UAV's agent publishes the message ending at step k
/// only when every reader of its samples has reported (wingman/consumed) taking step
/// k - window or later. kLockstepWindow full messages' worth of steps, whatever the batch: a
/// window of small batches covers as many steps in flight, and so as long a round trip through
/// a delayed or lossy network, as one of full batches (docs/performance.md#real-links); at most
/// kMaxWindowMessages messages. Bounds memory per link to kLockstepWindow full messages.
constexpr std::int64_t lockstep_window(std::size_t max_batch, std::size_t batch) {
  const std::size_t full = static_cast<std::size_t>(kLockstepWindow) * max_batch;
  const std::size_t most = kMaxWindowMessages * batch;
  return static_cast<std::int64_t>(full < most ? full : most);
}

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

/// The lockstep batch for --batch `requested` (0: as many steps as one message holds). Throws
/// std::invalid_argument naming --batch when more steps are asked for than fit one message.
std::size_t lockstep_batch(const SampleCodec& codec, std::int64_t record_every, std::size_t requested);

/// "starting", "ready", "running", "done", "failed", "lost".
std::string to_string(msg::AgentState s);

}  // namespace wingman::protocol
