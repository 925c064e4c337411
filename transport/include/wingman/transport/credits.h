// wingman/transport/credits.h: lockstep flow control. Every reader of a UAV's samples reports on
// wingman/consumed how far it has taken them, and that UAV's agent never publishes more than
// one window (protocol::lockstep_window) ahead of its slowest reader.
#pragma once

#include <fastdds/dds/publisher/DataWriter.hpp>

#include <cstdint>
#include <string>

#include "wingman/protocol/codec.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;

/// Credits a reader reports per window: each after a quarter of the window's steps. Not after
/// every message (a credit is a message of its own, with its acknowledgment), and not once per
/// half window: while a credit travels back the producer may only use what the last one
/// freed, and through a delayed network the window's round trips are what paces a run
/// (docs/performance.md#real-links).
inline constexpr std::int64_t kCreditsPerWindow = 4;

/// A reader's side of the lockstep credits for one UAV's samples. It reports how far it has
/// taken them every 1 / kCreditsPerWindow of the window (protocol::lockstep_window for the size
/// of the message just taken) and at the last step. It never stalls the producer: a producer
/// with batch B and window W waits only while its next message would end more than W steps
/// past the credit, i.e. while more than W - B steps it sent are uncredited; a reader credits
/// at W / 4 <= W - B (W is at least kLockstepWindow * B), so it has credited all it has taken
/// by then.
/// Before its first credit a reader says hello (a credit of step -1) once its reader of the
/// samples has matched their writer: a producer writes nothing until every reader has, because
/// a VOLATILE sample written before the reader's side matched never reaches it (agents fly as
/// soon as they are ready, and a reader may match later than its writer does).
class CreditReporter {
 public:
  /// `w` null: no credits (realtime). `max_batch`: the steps of a full message
  /// (SampleCodec::max_batch), which with the batch gives the window.
  CreditReporter(dds::DataWriter* w, std::string reader, std::string uav, std::int64_t last_step,
                 std::size_t max_batch)
      : w_(w), reader_(std::move(reader)), uav_(std::move(uav)), last_step_(last_step),
        max_batch_(max_batch) {}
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
  std::size_t max_batch_;
  std::int64_t credited_ = -1;
  bool hello_ = false;
};
/// A producer's value for a reader that has not said hello yet.
inline constexpr std::int64_t kNotMatched = -2;

/// Reports that `reader` has taken `uav`'s samples up to and including `step`.
void publish_consumed(dds::DataWriter* w, const std::string& reader, const std::string& uav,
                      std::int64_t step);

}  // namespace wingman::transport
