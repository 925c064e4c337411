#include "wingman/transport/credits.h"

#include <algorithm>

#include "wingmanPubSubTypes.h"

namespace wingman::transport {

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
  const std::int64_t every =
      protocol::lockstep_window(max_batch_, std::max<std::size_t>(batch, 1)) / kCreditsPerWindow;
  if (through - credited_ < every && through < last_step_) return;
  publish_consumed(w_, reader_, uav_, through);
  credited_ = through;
}

void CreditReporter::finish(std::int64_t through) {
  if (!w_ || through <= credited_) return;
  publish_consumed(w_, reader_, uav_, through);
  credited_ = through;
}


}  // namespace wingman::transport
