// wingman/transport/credits.h: lockstep flow control. Every reader of a UAV's samples reports on
// wingman/consumed how far it has taken them, and that UAV's agent never publishes more than
// kLockstepWindow messages ahead of its slowest reader.
#pragma once

#include <fastdds/dds/publisher/DataWriter.hpp>

#include <cstdint>
#include <string>

#include "wingman/protocol/codec.h"

namespace wingman::transport {

namespace dds = eprosima::fastdds::dds;
using protocol::kLockstepWindow;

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

/// Reports that `reader` has taken `uav`'s samples up to and including `step`.
void publish_consumed(dds::DataWriter* w, const std::string& reader, const std::string& uav,
                      std::int64_t step);

}  // namespace wingman::transport
