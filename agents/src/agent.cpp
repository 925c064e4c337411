#include "wingman/agents/agent.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

#include "wingman/agents/boundary.h"
#include "wingman/agents/dds.h"
#include "wingman/agents/leader_input.h"
#include "wingman/agents/runtime.h"
#include "wingman/sim/sim.h"

namespace wingman::agents {

namespace {
using Clock_t = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
const ReturnCode_t kOk = ReturnCode_t::RETCODE_OK;

/// Realtime: the shortest wall time between two record messages to the monitor.
constexpr std::chrono::milliseconds kRealtimeRecordPeriod{100};
}  // namespace

struct Agent::Impl {
  explicit Impl(const AgentOptions& o) : o_(o), s_(scenario::load_scenario(o.scenario)), codec_(s_) {
    const auto idx = s_.formation.find(o.uav);
    if (!idx)
      throw std::invalid_argument("--uav " + o.uav + ": no such UAV in the topology " +
                                  s_.topology_path);
    index_ = *idx;
    uav_ = std::make_unique<core::UavSim>(scenario::plan_uav(s_, index_).config);
    const auto& tu = s_.formation.uav(index_);
    if (tu.leader) tracker_.emplace(s_.tolerance);
    followers_ = static_cast<int>(tu.children.size());
    dds_ = std::make_unique<Dds>(o.dds, "wingman-agent " + o.uav);
    status_ = dds_->status_writer(o.uav);
    control_ = dds_->control_reader(&notifier_);
    // Every step for our followers (none for a leaf); the recorded steps for the monitor.
    if (followers_ > 0) writer_ = dds_->sample_writer(o.uav, o.clock);
    records_w_ = dds_->record_writer(o.uav, o.clock);
    out_.uav(o.uav);
    rec_.uav(o.uav);
    out_.stride(codec_.stride());
    rec_.stride(codec_.stride());
    if (tu.leader)
      leader_ = std::make_unique<LeaderInput>(*dds_, o_, s_, codec_, o.uav,
                                              s_.formation.uav(*tu.leader).id, notifier_,
                                              [this] { check_stop(); }, boundary_);
    if (o.clock == Clock::kLockstep) {
      for (auto c : tu.children) consumed_[s_.formation.uav(c).id] = -1;
      consumed_[kMonitorReader] = -1;
      for (const auto& [r, k] : consumed_) consumed_r_.emplace_back(r, dds_->consumed_reader(o.uav, r, &notifier_));
      window_ = static_cast<std::int64_t>(kLockstepWindow * o.batch);
    }
  }

  int run() {
    try {
      publish_status(status_, o_.uav, msg::AGENT_STARTING, -1);
      wait_ready();
      publish_status(status_, o_.uav, msg::AGENT_READY, -1);
      spdlog::info("ready: {} follower(s) and the monitor matched{}", followers_,
                   leader_ ? ", leader " + leader_->leader() + " matched" : "");
      wait_start();
      publish_status(status_, o_.uav, msg::AGENT_RUNNING, -1);
      const auto t0 = Clock_t::now();
      if (o_.clock == Clock::kLockstep)
        run_lockstep();
      else
        run_realtime();
      const double secs = std::chrono::duration<double>(Clock_t::now() - t0).count();
      // DONE only once every subscriber has our samples: DONE travels on another topic and can
      // overtake the last samples (seen between containers on a bridge network), and the monitor
      // takes DONE with samples missing as lost data.
      for (auto* w : {writer_, records_w_})
        if (w && w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(10, 0)) != kOk)
          spdlog::warn("not every subscriber acknowledged the last samples within 10 s");
      publish_status(status_, o_.uav, msg::AGENT_DONE, s_.steps);
      status_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
      if (boundary_.dropped() > 0) spdlog::warn("{}", boundary_.summary());
      spdlog::info("done: {} steps in {:.3f} s ({:.1f}x real time){}", s_.steps + 1, secs,
                   s_.duration / std::max(secs, 1e-9),
                   o_.clock == Clock::kRealtime
                       ? fmt::format(", worst lag {:.3f} ms, last step's lag {:.3f} ms",
                                     worst_lag_ms_, last_lag_ms_)
                       : "");
      return 0;
    } catch (const std::exception& e) {
      const std::string why = e.what();
      spdlog::error("{}", why);
      if (boundary_.dropped() > 0) spdlog::warn("{}", boundary_.summary());
      publish_status(status_, o_.uav, msg::AGENT_FAILED, last_step_, why);
      for (auto* w : {writer_, records_w_})
        if (w) w->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(1, 0));
      status_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
      return 2;
    }
  }

  /// Throws Failure on a signal or a STOP command.
  void check_stop() {
    if (stop_requested()) throw Failure("stopped by a signal");
    msg::RunControl c;
    dds::SampleInfo info;
    while (control_->take_next_sample(&c, &info) == kOk) {
      if (!info.valid_data) continue;
      if (const Verdict v = check_control(c)) {
        boundary_.reject("wingman/control", info, v);
        continue;
      }
      if (c.command() == msg::RUN_STOP) throw Failure("stopped: " + c.reason().to_string());
      if (c.command() == msg::RUN_START) started_ = true;
    }
  }

  void wait_ready() {
    const auto deadline = Clock_t::now() + o_.start_timeout;
    for (;;) {
      check_stop();
      dds::PublicationMatchedStatus pub, rec;
      if (writer_) writer_->get_publication_matched_status(pub);
      records_w_->get_publication_matched_status(rec);
      const bool leader_ok = !leader_ || leader_->matched();
      const bool followers_ok = pub.current_count >= followers_, monitor_ok = rec.current_count >= 1;
      if (followers_ok && monitor_ok && leader_ok) return;
      if (Clock_t::now() > deadline) {
        std::vector<std::string> missing;
        if (!followers_ok)
          missing.push_back(fmt::format("{} of its {} followers", followers_ - pub.current_count, followers_));
        if (!monitor_ok) missing.push_back("the monitor");
        if (!leader_ok) missing.push_back("its leader " + leader_->leader());
        std::string what;
        for (const auto& m : missing) what += (what.empty() ? "" : " and ") + m;
        throw Failure(fmt::format("timed out after {} s waiting for {}", o_.start_timeout.count(), what));
      }
      notifier_.wait_for(std::chrono::milliseconds(50));
    }
  }

  void wait_start() {
    const auto deadline = Clock_t::now() + o_.start_timeout;
    while (!started_) {
      check_stop();
      if (started_) break;
      if (Clock_t::now() > deadline)
        throw Failure(fmt::format("timed out after {} s waiting for START from the monitor",
                                  o_.start_timeout.count()));
      notifier_.wait_for(std::chrono::milliseconds(50));
    }
  }

  /// Lockstep credits: the lowest step every reader of ours has taken.
  std::int64_t slowest_reader() {
    msg::Consumed c;
    dds::SampleInfo info;
    for (const auto& [r, reader] : consumed_r_)
      while (reader->take_next_sample(&c, &info) == kOk) {
        if (!info.valid_data) continue;
        const std::string topic = consumed_topic(o_.uav, r);
        Verdict v = check_consumed(c, r, o_.uav, s_.steps);
        if (v || !boundary_.from_writer(topic, info)) {
          if (v) boundary_.reject(topic, info, v);
          continue;
        }
        boundary_.accept(topic, info);
        consumed_[r] = std::max(consumed_[r], c.step());
      }
    std::int64_t m = std::numeric_limits<std::int64_t>::max();
    for (const auto& [r, k] : consumed_) m = std::min(m, k);
    return m;
  }

  /// Publishes the pending steps: in lockstep once every reader is within the credit window,
  /// waiting (bounded by the stall timeout) while one lags.
  void flush() {
    if (through_ == last_step_) return;  // nothing new
    const std::int64_t last = through_;
    const auto deadline = Clock_t::now() + o_.stall_timeout;
    if (!consumed_r_.empty()) {
      while (last - slowest_reader() > window_) {
        check_stop();
        if (Clock_t::now() > deadline) {
          std::string lagging;
          for (const auto& [r, k] : consumed_)
            if (last - k > window_) lagging += (lagging.empty() ? "" : ", ") + r + " (step " + std::to_string(k) + ")";
          throw Failure(fmt::format("readers took no samples for {} s: {}", o_.stall_timeout.count(), lagging));
        }
        notifier_.wait_for(std::chrono::milliseconds(20));
      }
    }
    rec_.through(last);
    rec_.last_outside(tracker_ ? tracker_->last_outside() : -1);
    write(writer_, out_, last);
    // Lockstep: every flush, for the credits. Realtime: the monitor is decimated, at most one
    // message per kRealtimeRecordPeriod of wall time (and the last step), however fast agents
    // publish to their followers; the records it holds are all there, only later.
    const bool records_due =
        o_.clock == Clock::kLockstep || last == s_.steps ||
        (!rec_.steps().empty() && Clock_t::now() - last_record_ >= kRealtimeRecordPeriod);
    if (records_due) {
      write(records_w_, rec_, last);
      last_record_ = Clock_t::now();
      rec_.steps().clear();
      rec_.values().clear();
    }
    last_step_ = last;
    out_.values().clear();
  }

  /// Writes one message (nothing when `w` is null), retrying while the history is full.
  template <class Msg>
  void write(dds::DataWriter* w, Msg& m, std::int64_t last) {
    if (!w) return;
    const auto deadline = Clock_t::now() + o_.stall_timeout;
    while (!w->write(&m)) {  // write blocks up to 100 ms when the history is full
      check_stop();
      if (Clock_t::now() > deadline)
        throw Failure(fmt::format("no subscriber took samples for {} s (step {})",
                                  o_.stall_timeout.count(), last));
    }
  }

  /// After step k: the sample for the followers, the record for the monitor, our tracking.
  void add(std::int64_t k, const core::Sample& x, const core::Sample* leader) {
    if (tracker_) tracker_->observe(k, x.x, leader->x);
    if (writer_) {
      if (out_.values().empty()) out_.first_step(k);
      codec_.append(x, out_.values());
    }
    if (s_.recorded(k)) {
      rec_.steps().push_back(k);
      codec_.append(x, rec_.values());
    }
    through_ = k;
  }

  void run_lockstep() {
    out_.values().reserve(o_.batch * codec_.stride());
    for (std::int64_t k = 0; k <= s_.steps; ++k) {
      const core::Sample* ls = nullptr;
      if (leader_) {
        if (!leader_->ready()) flush();  // never wait for input while holding output others need
        ls = &leader_->at(k);
      }
      const core::Sample& x = uav_->step(k, ls);
      add(k, x, ls);
      if (leader_) leader_->pop();
      if (static_cast<std::size_t>(through_ - last_step_) >= o_.batch) {
        flush();
        check_stop();
      }
    }
    flush();
  }

  /// Realtime: steps in chunks of one publish period (1 / --publish-rate of wall time, at most
  /// kMaxBatch steps). A chunk is computed once the wall clock reaches its last step, on the
  /// newest leader sample held then (zero-order hold), and published at once: nothing is
  /// computed ahead of its time, and an agent wakes once per period, not once per step.
  void run_realtime() {
    const auto t0 = Clock_t::now();
    const double step_wall = s_.dt / o_.rate;  // wall seconds per step
    const auto every = static_cast<std::int64_t>(std::clamp(
        std::floor(1.0 / (o_.publish_rate * step_wall)), 1.0, static_cast<double>(kMaxBatch)));
    core::Sample held;
    for (std::int64_t k0 = 0; k0 <= s_.steps; k0 += every) {
      const std::int64_t k1 = std::min(s_.steps, k0 + every - 1);
      const auto target = t0 + std::chrono::duration_cast<Clock_t::duration>(
                                   std::chrono::duration<double>(static_cast<double>(k1) * step_wall));
      while (Clock_t::now() < target) {
        check_stop();
        std::this_thread::sleep_until(std::min(target, Clock_t::now() + std::chrono::milliseconds(50)));
      }
      last_lag_ms_ = std::chrono::duration<double, std::milli>(Clock_t::now() - target).count();
      worst_lag_ms_ = std::max(worst_lag_ms_, last_lag_ms_);
      if (leader_) held = leader_->newest(k0);
      for (std::int64_t k = k0; k <= k1; ++k) {
        held.step = k;
        const core::Sample* ls = leader_ ? &held : nullptr;
        const core::Sample& x = uav_->step(k, ls);
        add(k, x, ls);
      }
      flush();
      check_stop();
    }
  }

  AgentOptions o_;
  scenario::Scenario s_;
  SampleCodec codec_;
  topology::UavIndex index_ = 0;
  std::unique_ptr<core::UavSim> uav_;
  int followers_ = 0;
  std::optional<sim::FollowerTracker> tracker_;  ///< followers: error against the leader
  Notifier notifier_;
  std::unique_ptr<Dds> dds_;
  dds::DataWriter* status_ = nullptr;
  dds::DataReader* control_ = nullptr;
  dds::DataWriter* writer_ = nullptr;     ///< samples, for our followers (null: none)
  dds::DataWriter* records_w_ = nullptr;  ///< records, for the monitor
  Boundary boundary_;                     ///< what this agent drops of what it takes
  std::unique_ptr<LeaderInput> leader_;   ///< followers: the leader's samples
  /// lockstep: credit readers, one per reader of our samples
  std::vector<std::pair<std::string, dds::DataReader*>> consumed_r_;
  std::map<std::string, std::int64_t> consumed_;  ///< lockstep: reader -> last step it took
  std::int64_t window_ = 0;
  msg::UavSamples out_;
  msg::UavRecords rec_;
  std::int64_t through_ = -1;  ///< last step computed
  std::int64_t last_step_ = -1;  ///< last step published
  bool started_ = false;
  double worst_lag_ms_ = 0;  ///< realtime: latest start of a chunk behind its wall-clock time
  double last_lag_ms_ = 0;   ///< realtime: that of the last chunk (a growing lag shows here)
  Clock_t::time_point last_record_{};  ///< realtime: when records last went to the monitor
};

Agent::Agent(const AgentOptions& o) : impl_(std::make_unique<Impl>(o)) {}
Agent::~Agent() = default;
int Agent::run() { return impl_->run(); }

}  // namespace wingman::agents
