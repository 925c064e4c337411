#include "wingman/protocol/boundary.h"
#include "wingman/protocol/topics.h"

#include <fastdds/rtps/common/InstanceHandle.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <sstream>

namespace wingman::protocol {

namespace {

using eprosima::fastrtps::rtps::GUID_t;

Verdict bad(std::string kind, std::string detail) { return {std::move(kind), std::move(detail)}; }

/// Values of `n` steps of `stride` doubles: finite, bounded, t of step k exactly k * dt.
/// `step_of(i)` gives block i's step.
template <class StepOf>
Verdict check_values(const std::vector<double>& v, std::size_t n, std::size_t stride, double dt,
                     StepOf step_of) {
  for (std::size_t i = 0; i < n; ++i) {
    const double* p = v.data() + i * stride;
    for (std::size_t j = 0; j < stride; ++j) {
      if (!std::isfinite(p[j]))
        return bad("non-finite", "value " + std::to_string(j) + " of step " + std::to_string(step_of(i)) +
                                     " is " + std::to_string(p[j]));
      if (std::abs(p[j]) > kMaxMagnitude)
        return bad("out of range", "value " + std::to_string(j) + " of step " +
                                       std::to_string(step_of(i)) + " is " + fmt::format("{:g}", p[j]) +
                                       ", beyond +-" + fmt::format("{:g}", kMaxMagnitude));
    }
    if (p[0] != static_cast<double>(step_of(i)) * dt)
      return bad("time", "step " + std::to_string(step_of(i)) + " carries t = " + fmt::format("{:g}", p[0]) +
                             " s, expected " + fmt::format("{:g}", static_cast<double>(step_of(i)) * dt));
  }
  return {};
}

/// `s` with every byte outside printable ASCII shown as '?' (what a log line may quote).
std::string printable(std::string s) {
  for (char& ch : s)
    if (static_cast<unsigned char>(ch) < 0x20 || static_cast<unsigned char>(ch) > 0x7e) ch = '?';
  return s;
}

Verdict check_layout(std::uint16_t stride, std::size_t values, const Expect& e) {
  if (stride != e.codec->stride())
    return bad("stride", std::to_string(stride) + " values per step, expected " +
                             std::to_string(e.codec->stride()));
  if (values == 0 || values % stride != 0)
    return bad("size", std::to_string(values) + " values, not whole steps of " + std::to_string(stride));
  if (values > kMaxValues)  // the IDL bound: what SampleCodec::max_batch fills
    return bad("size", std::to_string(values) + " values in one message, at most " +
                           std::to_string(kMaxValues));
  return {};
}

}  // namespace

Verdict check_samples(const msg::UavSamples& m, const std::string& uav, const Expect& e) {
  if (m.uav().to_string() != uav) return bad("key", "UAV '" + m.uav().to_string() + "' on " + uav + "'s topic");
  if (auto v = check_layout(m.stride(), m.values().size(), e)) return v;
  const std::size_t n = m.values().size() / m.stride();
  if (m.first_step() < 0 || m.first_step() + static_cast<std::int64_t>(n) - 1 > e.steps)
    return bad("step range", "steps " + std::to_string(m.first_step()) + ".." +
                                 std::to_string(m.first_step() + static_cast<std::int64_t>(n) - 1) +
                                 ", the run has 0.." + std::to_string(e.steps));
  return check_values(m.values(), n, m.stride(), e.dt,
                      [&](std::size_t i) { return m.first_step() + static_cast<std::int64_t>(i); });
}

Verdict check_records(const msg::UavRecords& m, const std::string& uav, const Expect& e,
                      std::int64_t record_every) {
  if (m.uav().to_string() != uav) return bad("key", "UAV '" + m.uav().to_string() + "' on " + uav + "'s topic");
  const auto& steps = m.steps();
  if (m.stride() != e.codec->stride())
    return bad("stride", std::to_string(m.stride()) + " values per step, expected " +
                             std::to_string(e.codec->stride()));
  if (m.values().size() != steps.size() * m.stride())
    return bad("size", std::to_string(m.values().size()) + " values for " + std::to_string(steps.size()) +
                           " steps of " + std::to_string(m.stride()));
  if (steps.size() > kMaxRecordSteps)  // the IDL bound (Fast DDS does not enforce it)
    return bad("size", std::to_string(steps.size()) + " recorded steps in one message, at most " +
                           std::to_string(kMaxRecordSteps));
  if (m.events().size() > kMaxEvents)  // the IDL bound, likewise
    return bad("size", std::to_string(m.events().size()) + " events in one message, at most " +
                           std::to_string(kMaxEvents));
  if (m.through() < -1 || m.through() > e.steps)
    return bad("step range", "through step " + std::to_string(m.through()) + ", the run has 0.." +
                                 std::to_string(e.steps));
  if (m.last_outside() < -1 || m.last_outside() > m.through())
    return bad("step range", "last_outside " + std::to_string(m.last_outside()) + " beyond through " +
                                 std::to_string(m.through()));
  for (std::size_t r = 0; r < steps.size(); ++r) {
    const std::int64_t k = steps[r];
    if (k < 0 || k > m.through() || (r > 0 && k <= steps[r - 1]))
      return bad("sequence", "recorded step " + std::to_string(k) + " out of order or beyond through " +
                                 std::to_string(m.through()));
    if (k % record_every != 0 && k != e.steps)
      return bad("sequence", "step " + std::to_string(k) + " is not a recorded step");
  }
  if (auto v = check_values(m.values(), steps.size(), m.stride(), e.dt, [&](std::size_t i) { return steps[i]; }))
    return v;
  if (m.no_reference_steps() < 0 || m.no_reference_steps() > m.through() + 1)
    return bad("step range", "no_reference_steps " + std::to_string(m.no_reference_steps()) +
                                 " beyond the " + std::to_string(m.through() + 1) + " steps flown");
  const auto known = [&](const std::string& id) { return !e.formation || e.formation->find(id).has_value(); };
  const std::string leader = m.leader().to_string();
  if (!leader.empty() && (leader == uav || !known(leader)))
    return bad("unknown UAV", "leader '" + leader + "'");
  for (const auto& ev : m.events()) {
    const std::string kind = ev.kind().to_string(), from = ev.from().to_string(), to = ev.to().to_string();
    if (kind != "lost" && kind != "cut" && kind != "restored" && kind != "switch")
      return bad("event", "unknown kind '" + printable(kind) + "'");
    if (ev.step() < 0 || ev.step() > m.through() + 1)
      return bad("event", kind + " at step " + std::to_string(ev.step()) + ", records through step " +
                              std::to_string(m.through()));
    for (const auto* id : {&from, &to})
      if (!id->empty() && (*id == uav || !known(*id)))
        return bad("unknown UAV", kind + " event naming '" + printable(*id) + "'");
    if (kind == "switch" && to.empty()) return bad("event", "a switch to no UAV");
    if ((kind == "cut" || kind == "restored") && from.empty()) return bad("event", kind + " of no link");
    for (const char ch : ev.cause().to_string())  // it is printed: no control characters
      if (static_cast<unsigned char>(ch) < 0x20 || ch == 0x7f)
        return bad("event", kind + " with a control character in its cause");
  }
  return {};
}

Verdict check_status(const msg::AgentStatus& m, const std::string& uav, std::int64_t steps) {
  if (m.uav().to_string() != uav) return bad("key", "status of '" + m.uav().to_string() + "' on " + uav + "'s topic");
  const auto s = static_cast<long long>(m.state());
  if (s < static_cast<long long>(msg::AGENT_STARTING) || s > static_cast<long long>(msg::AGENT_LOST))
    return bad("enum", "state " + std::to_string(s));
  if (m.step() < -1 || m.step() > steps)
    return bad("step range", "step " + std::to_string(m.step()) + ", the run has 0.." + std::to_string(steps));
  return {};
}

Verdict check_control(const msg::RunControl& m, const topology::Formation& formation) {
  const auto c = static_cast<long long>(m.command());
  if (c != static_cast<long long>(msg::RUN_START) && c != static_cast<long long>(msg::RUN_STOP) &&
      c != static_cast<long long>(msg::RUN_LOST) && c != static_cast<long long>(msg::RUN_SWITCH))
    return bad("enum", "command " + std::to_string(c));
  // RUN_LOST of "monitor": the launcher's notice that the run's monitor died (realtime: another
  // takes over, docs/distributed.md#a-monitor-that-dies).
  if (m.command() == msg::RUN_LOST && m.uav().to_string() != kMonitorReader && !formation.find(m.uav().to_string()))
    return bad("unknown UAV", "RUN_LOST of '" + printable(m.uav().to_string()) + "', not in the topology");
  if (m.command() == msg::RUN_SWITCH) {
    const auto f = formation.find(m.uav().to_string());
    const auto to = formation.find(m.to().to_string());
    if (!f || !to)
      return bad("unknown UAV", "RUN_SWITCH of '" + printable(m.uav().to_string()) + "' to '" +
                                    printable(m.to().to_string()) + "', not in the topology");
    if (*f == formation.lead() || *f == *to)
      return bad("switch", "RUN_SWITCH of '" + printable(m.uav().to_string()) + "' to '" +
                               printable(m.to().to_string()) + "' (the lead follows no one; no UAV follows itself)");
    if (m.step() < 0) return bad("step range", "RUN_SWITCH at step " + std::to_string(m.step()));
  }
  return {};
}

Verdict check_control_sender(const GUID_t& writer, const msg::RunControl& m,
                             const std::vector<std::string>& run_writers) {
  if (run_writers.empty()) return {};
  const std::string sender = participant_of(writer);
  if (std::find(run_writers.begin(), run_writers.end(), sender) != run_writers.end()) return {};
  std::string what;
  switch (m.command()) {
    case msg::RUN_START: what = "START"; break;
    case msg::RUN_STOP: what = "STOP"; break;
    case msg::RUN_LOST: what = "LOST"; break;
    case msg::RUN_SWITCH: what = "SWITCH"; break;
    default: what = "command " + std::to_string(static_cast<long long>(m.command()));
  }
  // One kind per command: each command a stranger tried is logged once, naming it.
  return bad("stranger " + what, "from a participant that is neither the run's launcher nor its monitor (reason '" +
                                     printable(m.reason().to_string().substr(0, 64)) + "')");
}

Verdict check_consumed(const msg::Consumed& m, const std::string& reader, const std::string& uav,
                       std::int64_t steps) {
  if (m.uav().to_string() != uav || m.reader().to_string() != reader)
    return bad("key", "credit of " + m.reader().to_string() + " for " + m.uav().to_string() + " on the topic of " +
                          reader + " for " + uav);
  if (m.step() < -1 || m.step() > steps)
    return bad("step range", "step " + std::to_string(m.step()) + ", the run has 0.." + std::to_string(steps));
  return {};
}

std::string participant_of(const GUID_t& writer) {
  std::ostringstream s;
  s << writer.guidPrefix;
  return s.str();
}

bool Boundary::from_run(const msg::RunControl& m, const dds::SampleInfo& info) {
  const Verdict v = check_control_sender(info.sample_identity.writer_guid(), m, control_from_);
  if (v) reject(control_topic(), info, v);
  return !v;
}

void Boundary::reject(const std::string& topic, const dds::SampleInfo& info, const Verdict& why) {
  ++dropped_;
  ++by_kind_[why.kind];
  const std::string sender = participant_of(info.sample_identity.writer_guid());
  senders_.insert(sender);
  if (logged_.insert({sender, topic, why.kind}).second)
    spdlog::warn("dropped a message on {} from participant {}: {}: {} (further ones of this kind "
                 "from it on this topic are only counted)",
                 topic, sender, why.kind, why.detail);
}

bool Boundary::from_writer(const std::string& topic, const dds::SampleInfo& info) {
  const GUID_t& w = info.sample_identity.writer_guid();
  const auto it = writer_.find(topic);
  if (it == writer_.end() || it->second == w) return true;
  if (reported_.insert(topic).second)
    spdlog::error("a second writer on {}, which only one process may write: participant {} "
                  "(its writer, whose messages are taken) and participant {} (whose messages are "
                  "dropped); without --security a stranger cannot be told from the UAV",
                  topic, participant_of(it->second), participant_of(w));
  reject(topic, info, {"second writer", "not the writer of " + topic});
  return false;
}

void Boundary::accept(const std::string& topic, const dds::SampleInfo& info) {
  writer_.emplace(topic, info.sample_identity.writer_guid());
}

void Boundary::check_matched(const std::string& topic, dds::DataReader* r) {
  if (reported_matched_.count(topic)) return;
  dds::SubscriptionMatchedStatus st;
  if (r->get_subscription_matched_status(st) != eprosima::fastrtps::types::ReturnCode_t::RETCODE_OK ||
      st.current_count <= 1)
    return;
  reported_matched_.insert(topic);
  const GUID_t other = eprosima::fastrtps::rtps::iHandle2GUID(st.last_publication_handle);
  const auto it = writer_.find(topic);
  spdlog::error("{} writers matched on {}, which only one process may write: participant {}{}; "
                "messages of any writer but the first accepted are dropped (without --security a "
                "stranger cannot be told from the UAV)",
                st.current_count, topic, participant_of(other),
                it != writer_.end() && it->second != other
                    ? " and participant " + participant_of(it->second) + " (its writer so far)"
                    : "");
}

std::string Boundary::summary() const {
  if (dropped_ == 0) return "";
  std::string s = "dropped " + std::to_string(dropped_) + " message(s) at the boundary:";
  bool first = true;
  for (const auto& [k, n] : by_kind_) {
    s += (first ? " " : ", ") + std::to_string(n) + " " + k;
    first = false;
  }
  s += "; from participant(s)";
  for (const auto& p : senders_) s += " " + p;
  return s;
}

}  // namespace wingman::protocol
