// The only file that spells wingman's topic names and partition.
#include "wingman/protocol/topics.h"

namespace wingman::protocol {

std::string partition(const std::string& run) { return "wingman/" + run; }
std::string any_partition() { return "wingman/*"; }
std::string any_topic() { return "wingman/*"; }

std::string sample_topic(const std::string& uav) { return "wingman/sample/" + uav; }
std::string record_topic(const std::string& uav) { return "wingman/record/" + uav; }
std::string status_topic(const std::string& uav) {
  return uav.empty() ? "wingman/status" : "wingman/status/" + uav;
}
std::string consumed_topic(const std::string& uav, const std::string& reader) {
  return "wingman/consumed/" + uav + (reader == kMonitorReader ? "" : "/" + reader);
}
std::string control_topic() { return "wingman/control"; }

}  // namespace wingman::protocol
