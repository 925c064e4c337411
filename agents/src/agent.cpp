#include "wingman/agents/agent.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <spdlog/spdlog.h>
#include <sys/resource.h>

#include <algorithm>
#include <deque>
#include <cmath>
#include <limits>
#include <map>
#include <thread>

#include "wingman/protocol/boundary.h"
#include "wingman/protocol/codec.h"
#include "wingman/transport/credits.h"
#include "wingman/transport/participant.h"
#include "wingman/protocol/topics.h"
#include "leader_input.h"
#include "pace.h"
#include "wingman/runtime/process.h"
#include "wingman/reference/links.h"
#include "wingman/reference/reference.h"
#include "wingman/sim/sim.h"

namespace wingman::agents {

namespace {
using Clock_t = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
const ReturnCode_t kOk = ReturnCode_t::RETCODE_OK;
/// Lockstep: the leaders' held messages are trimmed every this many steps. A held message is a
/// whole batch and is freed only once every step of it is behind, so a trim each step would walk
/// the sources for nothing on most steps; this way they hold at most this many steps more than
/// keep_steps.
constexpr std::int64_t kTrimEvery = 64;

/// What this process has cost so far, for the ready and done lines: "CPU 0.042 s, 560 page
/// faults" (user + system time; minor + major faults, each expensive in a VM and together a
/// large share of an agent's CPU: docs/performance.md#page-faults).
std::string usage_so_far() {
  rusage ru{};
  ::getrusage(RUSAGE_SELF, &ru);
  const auto s = [](const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); };
  return fmt::format("CPU {:.3f} s, {} page faults", s(ru.ru_utime) + s(ru.ru_stime),
                     ru.ru_minflt + ru.ru_majflt);
}

/// The scenario a fork server loaded before forking us (preload_scenario), if any.
std::optional<std::pair<std::string, scenario::Scenario>> g_preloaded;

/// The scenario at `path`: the preloaded one when it is that file (taken: one agent per process).
scenario::Scenario scenario_at(const std::string& path) {
  if (g_preloaded && g_preloaded->first == path) {
    scenario::Scenario s = std::move(g_preloaded->second);
    g_preloaded.reset();
    return s;
  }
  return scenario::load_scenario(path);
}
}  // namespace

void preload_scenario(const std::string& path) {
  try {
    g_preloaded.emplace(path, scenario::load_scenario(path));
    // Every design the agents will need, computed once here and inherited by each of them
    // (scenario::plan_uav keeps the designs a process computed).
    scenario::plan_formation(g_preloaded->second);
  } catch (const std::exception&) {
    g_preloaded.reset();  // the agents load it themselves and say what is wrong
  }
}

struct Agent::Impl {
  explicit Impl(const AgentOptions& o) : o_(o), s_(scenario_at(o.scenario)), codec_(s_) {
    const auto idx = s_.formation.find(o.uav);
    if (!idx)
      throw std::invalid_argument("--uav " + o.uav + ": no such UAV in the topology " +
                                  s_.topology_path);
    index_ = *idx;
    const core::UavConfig plan = scenario::plan_uav(s_, index_).config;
    uav_ = std::make_unique<core::UavSim>(plan);
    const auto& tu = s_.formation.uav(index_);
    if (tu.leader) tracker_.emplace(s_.tolerance);
    reference::LinkModel::Mode mode;
    if (o.clock == Clock::kRealtime) {
      mode.observed = index_;
      mode.grandparent_always = true;
      mode.playout = playout_steps(o, s_.dt);
    }
    model_ = std::make_unique<reference::LinkModel>(s_, mode);
    if (tu.leader) reference_.emplace(*model_, index_, plan);
    // Our readers: every follower that may take samples from us (nominal, backup, switch,
    // grandparent), and the monitor. READY waits for those that subscribe from the start; a
    // standby one subscribes when it needs us (LeaderInput).
    for (topology::UavIndex j = 0; j < s_.formation.size(); ++j) {
      const auto& c = model_->candidates(j);
      if (std::find(c.begin(), c.end(), index_) == c.end()) continue;
      readers_.push_back(j);
      const auto sb = standby(j);
      if (std::find(sb.begin(), sb.end(), index_) == sb.end()) ++followers_;
    }
    batch_ = lockstep_batch(codec_, s_.record_every, o.batch);
    // Static discovery meets exactly these: whom we may read from and who may read from us.
    std::vector<std::string> peers;
    for (auto j : model_->candidates(index_)) peers.push_back(s_.formation.uav(j).id);
    for (auto j : readers_) peers.push_back(s_.formation.uav(j).id);
    dds_ = std::make_unique<Dds>(for_participant(o.dds, s_.formation, o.uav, peers),
                                 "wingman-agent " + o.uav);
    status_ = dds_->status_writer(o.uav);
    control_ = dds_->control_reader(&notifier_);
    boundary_.control_from(o.dds.control_from);  // the run's launcher and monitor
    // Every step for our followers (none for a leaf); the recorded steps for the monitor.
    if (followers_ > 0) writer_ = dds_->sample_writer(o.uav, o.clock, &notifier_);
    records_w_ = dds_->record_writer(o.uav, o.clock, &notifier_);
    out_.uav(o.uav);
    rec_.uav(o.uav);
    out_.stride(codec_.stride());
    rec_.stride(codec_.stride());
    if (tu.leader)
      leader_ = std::make_unique<LeaderInput>(*dds_, o_, s_, codec_, index_,
                                              model_->candidates(index_), standby(index_), notifier_,
                                              [this] { check_stop(); }, boundary_);
    if (o.clock == Clock::kRealtime) {
      pace_.emplace(o_, s_.dt, s_.steps);
      // Nothing grows once the run has started (docs/performance.md#no-heap-growth-after-start):
      // a source's queue reaches keep_steps back from the chunk being computed, and holds up to
      // two chunks beyond it (the next one may have arrived).
      if (leader_) leader_->reserve(static_cast<std::size_t>(keep_steps() + 2 * pace_->every() + 1));
    }
    if (o.clock == Clock::kLockstep) {
      // One credit topic per reader of our samples: every candidate follower (nominal, backup,
      // switch target, grandparent) and the monitor.
      std::vector<std::string> credit_from;
      for (auto j : readers_) credit_from.push_back(s_.formation.uav(j).id);
      credit_from.push_back(kMonitorReader);
      credits_.emplace(*dds_, o.uav, credit_from, &notifier_,
                       lockstep_window(codec_.max_batch(s_.record_every), batch_), s_.steps, boundary_,
                       [this](const std::string& r) { return gone(r); });
    }
  }

  int run() {
    try {
      publish_status(status_, o_.uav, msg::AGENT_STARTING, -1);
      wait_ready();
      if (leader_) leader_->hello();
      publish_status(status_, o_.uav, msg::AGENT_READY, -1);
      spdlog::info("ready: {} reader(s) of our samples and the monitor matched{} ({})", followers_,
                   leader_ ? ", leaders matched: " + std::to_string(model_->candidates(index_).size())
                           : "",
                   usage_so_far());
      // Lockstep begins as soon as we are ready: the data decide the order of every step (we
      // wait for our leader's samples and our readers' credits), so when a UAV starts changes no
      // value, and the first UAVs fly while the last are still starting. START (every UAV
      // ready) only says that the formation is complete. Realtime waits for it: the formation
      // shares one wall-clock start.
      if (o_.clock == Clock::kRealtime) wait_start();
      publish_status(status_, o_.uav, msg::AGENT_RUNNING, -1);
      const auto t0 = Clock_t::now();
      if (o_.clock == Clock::kLockstep)
        run_lockstep();
      else
        run_realtime();
      const double secs = std::chrono::duration<double>(Clock_t::now() - t0).count();
      if (lost_) return leave(secs);
      report_end(msg::AGENT_DONE, s_.steps, "", std::chrono::seconds(10));
      if (boundary_.dropped() > 0) spdlog::warn("{}", boundary_.summary());
      spdlog::info("done: {} steps in {:.3f} s ({:.1f}x real time, {}){}", s_.steps + 1, secs,
                   s_.duration / std::max(secs, 1e-9), usage_so_far(),
                   pace_ ? pace_->summary(leader_ ? model_->playout_delay(index_) : -1) : "");
      return runtime::code(runtime::Exit::kOk);
    } catch (const std::exception& e) {
      const std::string why = e.what();
      spdlog::error("{}", why);
      if (boundary_.dropped() > 0) spdlog::warn("{}", boundary_.summary());
      report_end(msg::AGENT_FAILED, last_step_, why, std::chrono::seconds(1));
      return runtime::code(dynamic_cast<const Stopped*>(&e) ? runtime::Exit::kStopped
                                                             : runtime::Exit::kFailed);
    }
  }

  /// Throws Failure on a signal or a STOP command.
  void check_stop() {
    if (stop_requested()) throw Failure("stopped by a signal");
    msg::RunControl c;
    dds::SampleInfo info;
    while (control_->take_next_sample(&c, &info) == kOk) {
      if (!info.valid_data || !boundary_.from_run(c, info)) continue;
      if (const Verdict v = check_control(c, s_.formation)) {
        boundary_.reject(protocol::control_topic(), info, v);
        continue;
      }
      if (c.command() == msg::RUN_STOP) throw Stopped("stopped: " + c.reason().to_string());
      if (c.command() == msg::RUN_START && !started_ && o_.clock == Clock::kLockstep)
        spdlog::info("every UAV is ready (START), {} of our steps done", through_ + 1);
      if (c.command() == msg::RUN_START && !started_) {
        // How long START took to reach us, by its source timestamp (the monitor's clock: exact
        // on one host, across hosts as good as their clocks agree). Realtime agents count step 0
        // from when they took it, so this is how far this agent's clock is behind the monitor's
        // (docs/performance.md#data-driven-chunks-not-kept).
        const auto sent = std::chrono::system_clock::time_point(
            std::chrono::duration_cast<std::chrono::system_clock::duration>(
                std::chrono::seconds(info.source_timestamp.seconds()) +
                std::chrono::nanoseconds(info.source_timestamp.nanosec())));
        if (pace_)
          pace_->start_delay(std::chrono::duration<double, std::milli>(std::chrono::system_clock::now() - sent).count());
      }
      if (c.command() == msg::RUN_START) started_ = true;
      if (c.command() == msg::RUN_LOST && c.uav().to_string() == kMonitorReader) monitor_lost(c.reason().to_string());
      else if (c.command() == msg::RUN_LOST) lost_notice(c.uav().to_string(), c.reason().to_string());
      if (c.command() == msg::RUN_SWITCH) operator_switch(c.uav().to_string(), c.to().to_string(), c.step());
    }
  }

  /// An operator's live re-parenting (RUN_SWITCH, the monitor's --http-control), realtime only:
  /// a scenario's `switch` event of that step (LinkModel::switch_at: a step already computed
  /// becomes the first one not computed); the follower subscribes to a standby target at once.
  void operator_switch(const std::string& uav, const std::string& to, std::int64_t step) {
    const auto i = s_.formation.find(uav), l = s_.formation.find(to);
    if (!i || !l) return;  // check_control refuses these
    if (o_.clock != Clock::kRealtime || step > s_.steps)
      return spdlog::warn("ignored the operator's switch of {} to {} at step {}: {}", uav, to, step,
                          o_.clock != Clock::kRealtime ? "lockstep runs are not steered" : "after the end");
    const auto& c = model_->candidates(*i);
    if (*i == index_ && std::find(c.begin(), c.end(), *l) == c.end())
      spdlog::warn("the operator's switch to {} cannot take effect: we take no samples from it", to);
    else if (*i == index_ && leader_)
      leader_->subscribe_standby("the operator's switch to " + to);
    const std::int64_t at = model_->switch_at(*i, *l, step, "operator");
    if (*i == index_) spdlog::info("operator: follow {} from step {} (asked for step {})", to, at, step);
  }

  void wait_ready() {
    const auto begin = Clock_t::now(), deadline = begin + o_.start_timeout;
    auto next_note = begin + std::chrono::seconds(5);
    for (;;) {
      check_stop();
      dds::PublicationMatchedStatus pub, rec;
      if (writer_) writer_->get_publication_matched_status(pub);
      records_w_->get_publication_matched_status(rec);
      const std::vector<std::string> unmatched =
          leader_ ? leader_->unmatched() : std::vector<std::string>{};
      const bool leader_ok = unmatched.empty();
      const bool followers_ok = pub.current_count >= followers_, monitor_ok = rec.current_count >= 1;
      if (followers_ok && monitor_ok && leader_ok) return;
      const auto now = Clock_t::now();
      if (now > deadline || now > next_note) {
        std::vector<std::string> missing;
        if (!followers_ok)
          missing.push_back(fmt::format("{} of its {} followers", followers_ - pub.current_count, followers_));
        if (!monitor_ok) missing.push_back("the monitor");
        if (!leader_ok) {
          std::string ids;
          for (const auto& id : unmatched) ids += (ids.empty() ? "" : ", ") + id;
          missing.push_back("its leader(s) " + ids);
        }
        std::string what;
        for (const auto& m : missing) what += (what.empty() ? "" : " and ") + m;
        if (now > deadline)
          throw Failure(fmt::format("timed out after {} s waiting for {}", o_.start_timeout.count(), what));
        // What a start that hangs is waiting for, in the log before the monitor gives up, with
        // what discovery has seen of it (participant or endpoint discovery).
        std::string seen;
        if (!followers_ok)
          for (auto j : readers_) {
            const std::string& id = s_.formation.uav(j).id;
            seen += "; " + dds_->discovery_of("wingman-agent " + id, sample_topic(o_.uav));
          }
        for (const std::string& id : unmatched)
          seen += "; " + dds_->discovery_of("wingman-agent " + id, sample_topic(id));
        spdlog::info("still waiting for {} (after {:.0f} s){}", what,
                     std::chrono::duration<double>(now - begin).count(), seen);
        next_note = now + std::chrono::seconds(10);
      }
      notifier_.wait_for(kIdleWait);
    }
  }

  /// How long a wait for our peers may last: --stall-timeout once the formation is complete
  /// (START); before that (lockstep starts at once) a peer may still be starting, and the
  /// monitor fails the run after --start-timeout if one never is.
  std::chrono::seconds patience() const {
    return started_ ? o_.stall_timeout : o_.start_timeout + o_.stall_timeout;
  }

  void wait_start() {
    const auto deadline = Clock_t::now() + o_.start_timeout;
    while (!started_) {
      check_stop();
      if (started_) break;
      if (Clock_t::now() > deadline)
        throw Failure(fmt::format("timed out after {} s waiting for START from the monitor",
                                  o_.start_timeout.count()));
      notifier_.wait_for(kIdleWait);
    }
  }

  /// Publishes the pending steps: in lockstep once every reader is within the credit window,
  /// waiting (bounded by the stall timeout) while one lags.
  void flush(bool final = false) {
    if (through_ != last_step_) {
      const std::int64_t last = through_;
      const auto patient = patience();  // fixed for this wait (START may come during it)
      const auto deadline = Clock_t::now() + patient;
      if (credits_)
        while (!credits_->allows(last)) {
          check_stop();
          if (Clock_t::now() > deadline)
            throw Failure(fmt::format("readers took no samples for {} s: {}", patient.count(),
                                      credits_->lagging(last)));
          notifier_.wait_for(kIdleWait);
          // Meanwhile take (and credit) what our sources sent up to our step: a producer of ours
          // may be waiting for that credit while our reader waits for it (see LeaderInput::wait).
          if (leader_) leader_->poll(last);
        }
      write(writer_, out_, last);
      out_.values().clear();
      last_step_ = last;
    } else if (!final) {
      return;  // nothing new
    }
    // Lockstep: every flush, for the credits. Realtime: the monitor is decimated, at most one
    // message per realtime_record_period of wall time (and the last step), however fast agents
    // publish to their followers, and before the next chunk's records could pass the IDL's
    // bound of kMaxRecordSteps (a fast --rate with a short record_interval records more than
    // that per period); the records it holds are all there, only later. The final flush sends
    // whatever records and events are left.
    const bool records_due =
        o_.clock == Clock::kLockstep || last_step_ == s_.steps ||
        (!rec_.steps().empty() && Clock_t::now() - last_record_ >= record_period_) ||
        rec_.steps().size() + chunk_records_ > kMaxRecordSteps ||
        (final && (!rec_.steps().empty() || !events_.empty()));
    if (records_due) send_records();
    while (final && !events_.empty())  // at most 16 events a message
      if (!send_records()) events_.clear();  // events of later steps never come due: do not spin
  }

  /// One record message: the recorded steps taken since the last one, our tracking, and our
  /// events up to the step after the last published one (a "lost" one takes effect there).
  /// Returns whether it carried any event.
  bool send_records() {
    rec_.through(last_step_);
    rec_.last_outside(tracker_ ? tracker_->last_outside() : -1);
    rec_.leader(model_->leader(index_) ? s_.formation.uav(*model_->leader(index_)).id : "");
    rec_.no_reference_steps(model_->no_reference_steps(index_));
    rec_.events().clear();
    while (!events_.empty() && rec_.events().size() < protocol::kMaxEvents &&
           events_.front().step <= last_step_ + 1) {
      const reference::Event& e = events_.front();
      msg::LinkEvent m;
      m.step(e.step);
      m.kind(e.kind);
      m.from(e.from);
      m.to(e.to);
      m.cause(e.cause.substr(0, protocol::kMaxCauseLength));
      rec_.events().push_back(m);
      events_.pop_front();
    }
    const bool sent_events = !rec_.events().empty();
    write(records_w_, rec_, last_step_);
    last_record_ = Clock_t::now();
    rec_.steps().clear();
    rec_.values().clear();
    rec_.events().clear();
    return sent_events;
  }

  /// Writes one message (nothing when `w` is null), retrying while the history is full.
  template <class Msg>
  void write(dds::DataWriter* w, Msg& m, std::int64_t last) {
    if (!w) return;
    const auto patient = patience();
    const auto deadline = Clock_t::now() + patient;
    while (!w->write(&m)) {  // write blocks up to 100 ms when the history is full
      check_stop();
      if (Clock_t::now() > deadline)
        throw Failure(fmt::format("no subscriber took samples for {} s (step {})",
                                  patient.count(), last));
    }
  }

  /// After step k: the sample for the followers, the record for the monitor, our tracking
  /// (against `track`: the current leader's sample of step k, or what we hold of it).
  void add(std::int64_t k, const core::Sample& x, const core::Sample* track) {
    if (tracker_ && track) tracker_->observe(k, x.x, track->x);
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

  /// Whether reader `r` (a UAV id, or "monitor") has left the formation: no credit from it is
  /// waited for any more.
  bool gone(const std::string& r) const {
    if (r == "monitor") return false;
    const auto j = s_.formation.find(r);
    return j && model_->lost_at(*j) >= 0 && model_->lost_at(*j) <= std::max<std::int64_t>(through_ + 1, 0);
  }

  /// The launcher saw the run's monitor die (realtime: another takes over the records). Its
  /// participant stays matched (the lease is infinite), and its readers never acknowledge: the
  /// end waits for the records' acknowledgment briefly, as the live monitor's comes at once.
  void monitor_lost(const std::string& why) {
    spdlog::warn("the run's monitor is lost ({}); flying on while another takes over", why);
    ack_patience_ = std::chrono::seconds(1);
  }

  /// The launcher saw UAV `id` die without a plan.
  void lost_notice(const std::string& id, const std::string& why) {
    const auto j = s_.formation.find(id);
    if (!j || *j == index_) return;
    std::int64_t last = through_;  // what we know it computed: what we hold of it, else our step
    if (leader_)
      if (const core::Sample* x = leader_->newest(*j)) last = std::max(last, x->step);
    spdlog::warn("UAV {} is lost ({}); flying on without it", id, why);
    model_->lose(*j, last, why);
    take_events();
  }

  /// The model's events that are ours, for the records.
  void take_events() {
    for (auto& e : model_->take_events())
      if (e.uav == o_.uav) {
        spdlog::info("{}", reference::to_string(e));
        events_.push_back(std::move(e));
      }
  }

  /// Step k of a follower: the leader the model chose (re-parenting the controller when it
  /// changed), in lockstep once its sample of step k is here, and what the reference rule
  /// takes from our sources for the law and the tracking.
  reference::FollowerReference::Input inputs(std::int64_t k) {
    for (;;) {
      if (const auto plan = reference_->reparent()) {
        uav_->reparent(*plan);
        spdlog::info("re-parented onto {} at step {}", s_.formation.uav(reference_->planned_for()).id, k);
      }
      const topology::UavIndex l = reference_->planned_for();
      if (o_.clock == Clock::kLockstep && !model_->lost(l)) {
        leader_->poll(k);
        if (!leader_->at(l, k)) {
          flush();  // never wait for input while holding output others may need
          leader_->wait(l, k, patience(), [&] { return model_->lost(l) || model_->leader(index_) != l; });
          if (model_->lost(l) || model_->leader(index_) != l) continue;  // decided again
        }
      }
      return reference_->input(k, *leader_, *uav_);
    }
  }

  void run_lockstep() {
    out_.values().reserve(batch_ * codec_.stride());
    const std::int64_t keep = keep_steps();
    for (std::int64_t k = 0; k <= s_.steps; ++k) {
      if (!step(k)) break;
      if (leader_ && k % kTrimEvery == 0) leader_->trim(k - keep);
      if (static_cast<std::size_t>(through_ - last_step_) >= batch_ ||
          events_.size() >= protocol::kMaxEvents) {
        flush();
        check_stop();
      }
    }
    flush(true);
  }

  /// Step k, the same in both clocks: the link model's decisions for it, our step on the
  /// sample it picks, our sample and record. False when we left the formation at k.
  bool step(std::int64_t k) {
    model_->advance(k);
    take_events();
    if (model_->lost(index_)) {
      lost_ = true;
      return false;
    }
    reference::FollowerReference::Input in;
    if (leader_) in = inputs(k);
    const auto j = leader_ ? model_->sample_step(index_) : std::nullopt;
    if (j) oldest_flown_ = std::max(oldest_flown_, k - *j);
    if (leader_ && pace_) pace_->playout_seen(model_->playout_delay(index_));
    const core::Sample* x = nullptr;
    try {
      x = &uav_->step(k, in.law, !leader_ || in.adapt);
    } catch (const std::runtime_error& e) {  // say what the law flew on (a diagnosis, not a cure)
      if (!leader_) throw;
      const auto l = model_->leader(index_);
      throw std::runtime_error(fmt::format(
          "{} [at step {}: flying on {}, {}; oldest sample flown so far {} steps; {} steps without "
          "fresh data so far; lag behind the wall clock {:.1f} ms, worst {:.1f} ms; playout delay "
          "{} steps]",
          e.what(), k, l ? s_.formation.uav(*l).id : std::string("no leader"),
          j ? fmt::format("its sample of step {} ({} steps old)", *j, k - *j) : std::string("no sample yet"),
          oldest_flown_, model_->no_reference_steps(index_), pace_ ? pace_->last_lag_ms() : 0.0,
          pace_ ? pace_->worst_lag_ms() : 0.0,
          model_->playout_delay(index_)));
    }
    add(k, *x, in.track);
    return true;
  }

  /// Realtime: steps in chunks of one publish period (1 / --publish-rate of wall time, at most
  /// kMaxBatch steps). A chunk is computed once the wall clock reaches its last step, on what
  /// has arrived by then (the reference rule picks the sample; stale data: hold, see
  /// reference/reference.h), and published at once: nothing is computed ahead of its time, and an agent
  /// wakes once per period, not once per step.
  void run_realtime() {
    pace_->begin();
    const std::int64_t every = pace_->every();
    const std::int64_t keep = keep_steps();
    for (std::int64_t k0 = 0; k0 <= s_.steps && !lost_; k0 += every) {
      const std::int64_t k1 = std::min(s_.steps, k0 + every - 1);
      pace_->wait_for(k1, [this] { check_stop(); });
      if (leader_) {
        leader_->poll_realtime(*model_, k1);
        leader_->trim(k0 - keep);
      }
      for (std::int64_t k = k0; k <= k1; ++k)
        if (!step(k)) break;
      flush();
      check_stop();
    }
    flush(true);
  }

  /// Follower j's standby sources: realtime, in a formation without faults configured, the
  /// grandparent it may fall back on (reference::LinkModel::Mode::grandparent_always) is subscribed to
  /// only when j's leader is lost or silent: every source costs its follower a delivery per
  /// publish period, and its producer a send (docs/performance.md#standby-grandparents). Empty
  /// otherwise.
  std::vector<topology::UavIndex> standby(topology::UavIndex j) const {
    std::vector<topology::UavIndex> out;
    if (o_.clock != Clock::kRealtime) return out;
    const auto eager = scenario::leader_candidates(s_, j, false);
    for (auto c : model_->candidates(j))
      if (std::find(eager.begin(), eager.end(), c) == eager.end()) out.push_back(c);
    return out;
  }

  /// How far back the sample buffers reach (the reference rule's buffer depth).
  std::int64_t keep_steps() const { return model_->depth(); }

  /// A planned loss (or orphaning): this UAV leaves at step through_ + 1. Its samples and
  /// records so far are out; it credits all it took, says LOST, and ends with exit code 0.
  int leave(double secs) {
    if (leader_) leader_->finish();
    report_end(msg::AGENT_LOST, through_, "left the formation", std::chrono::seconds(10));
    spdlog::info("lost at step {} as planned, after {:.3f} s", through_ + 1, secs);
    return runtime::code(runtime::Exit::kOk);
  }

  /// How every run of this agent ends (done, failed, left): the samples and records it sent
  /// get up to `patience` to be acknowledged by every subscriber, then the status's own
  /// acknowledgment at most 2 s. DONE and LOST wait for the samples first: the status travels on
  /// another topic and can overtake the last samples (between containers on a bridge network),
  /// and the monitor takes DONE with samples missing as lost data. FAILED goes first: the run
  /// must stop, and what this agent sent is moot.
  void report_end(msg::AgentState state, std::int64_t step, const std::string& reason,
                  std::chrono::seconds patience) {
    const bool failed = state == msg::AGENT_FAILED;
    if (failed) publish_status(status_, o_.uav, state, step, reason);
    const eprosima::fastrtps::Duration_t wait(static_cast<std::int32_t>(std::min(patience, ack_patience_).count()), 0);
    for (auto* w : {writer_, records_w_})
      if (w && w->wait_for_acknowledgments(wait) != kOk && state == msg::AGENT_DONE)
        spdlog::warn("not every subscriber acknowledged the last samples within {} s",
                     std::min(patience, ack_patience_).count());
    if (!failed) publish_status(status_, o_.uav, state, step, reason);
    status_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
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
  std::unique_ptr<LeaderInput> leader_;   ///< followers: the samples of every possible leader
  std::unique_ptr<reference::LinkModel> model_;  ///< who we follow, which sample, failover
  /// Followers: the reference rule's side of ours (re-parenting, the sample in use).
  std::optional<reference::FollowerReference> reference_;
  std::vector<topology::UavIndex> readers_;  ///< followers that may read our samples
  std::deque<reference::Event> events_;          ///< ours, not yet sent with the records
  bool lost_ = false;                      ///< we left the formation (planned)
  std::int64_t oldest_flown_ = 0;          ///< largest age of a flown leader sample [steps]
  std::optional<RealtimePace> pace_;       ///< realtime: the wall clock's side of the loop
  std::optional<CreditWindow> credits_;    ///< lockstep: the readers' credits of our samples
  std::size_t batch_ = 0;  ///< lockstep: steps per message
  msg::UavSamples out_;
  msg::UavRecords rec_;
  std::int64_t through_ = -1;  ///< last step computed
  std::int64_t last_step_ = -1;  ///< last step published
  bool started_ = false;
  /// The longest the end waits for its samples' acknowledgment (short once a monitor died)
  std::chrono::seconds ack_patience_{std::chrono::seconds::max()};
  Clock_t::time_point last_record_{};  ///< realtime: when records last went to the monitor
  const std::chrono::milliseconds record_period_ = realtime_record_period(s_.formation.size());
  /// Realtime: the most recorded steps one chunk adds to the records pending.
  const std::size_t chunk_records_ =
      static_cast<std::size_t>(chunk_steps(o_, s_.dt) / std::max<std::int64_t>(s_.record_every, 1) + 1);
};

Agent::Agent(const AgentOptions& o) : impl_(std::make_unique<Impl>(o)) {}
Agent::~Agent() = default;
int Agent::run() { return impl_->run(); }

}  // namespace wingman::agents
