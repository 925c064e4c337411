// wingman/protocol/topics.h: the one table of wingman's topic names and the partition of a run.
//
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

#include <string>

namespace wingman::protocol {

/// The DDS partition of run `run`: wingman/<run>.
std::string partition(const std::string& run);
/// Every partition of every run (wingman/*): what DDS-Security permissions grant.
std::string any_partition();
/// Every wingman topic (wingman/*): what DDS-Security governance rules cover.
std::string any_topic();

/// wingman/sample/<uav>.
std::string sample_topic(const std::string& uav);
/// wingman/record/<uav>.
std::string record_topic(const std::string& uav);
/// The monitor's name as a credit reader (the Consumed key `reader`).
inline const std::string kMonitorReader = "monitor";
/// wingman/consumed/<uav> for the monitor's credits, wingman/consumed/<uav>/<reader> for a
/// follower's.
std::string consumed_topic(const std::string& uav, const std::string& reader);
/// wingman/status/<uav>; wingman/status (the monitor's) for an empty `uav`.
std::string status_topic(const std::string& uav);
/// wingman/control.
std::string control_topic();
/// The registered type names of the topics (idl/wingman.idl).
inline constexpr const char* kSamplesType = "wingman::msg::UavSamples";
inline constexpr const char* kRecordsType = "wingman::msg::UavRecords";
inline constexpr const char* kStatusType = "wingman::msg::AgentStatus";
inline constexpr const char* kControlType = "wingman::msg::RunControl";
inline constexpr const char* kConsumedType = "wingman::msg::Consumed";

}  // namespace wingman::protocol
