#include "wingman/monitor/monitor.h"

#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <thread>

#include "wingman/protocol/boundary.h"
#include "wingman/protocol/codec.h"
#include "wingman/protocol/topics.h"
#include "wingman/transport/credits.h"
#include "wingman/transport/notifier.h"
#include "wingman/transport/participant.h"
#include "wingman/monitor/live_view.h"
#include "wingman/runtime/process.h"
#include "wingman/core/ring_queue.h"
#include "wingman/reference/reference.h"
#include "wingman/sim/sim.h"
#include "wingman/util/process.h"
#include "wingman/util/text.h"
#include "attach.h"
#include "live_control.h"
#include "readiness.h"
#include "web_feed.h"

namespace wingman::monitor {

using protocol::Boundary;
using protocol::Expect;
using protocol::SampleCodec;
using protocol::Verdict;
using protocol::check_consumed;
using protocol::check_control;
using protocol::check_records;
using protocol::check_samples;
using protocol::check_status;
using protocol::consumed_topic;
using protocol::kLockstepWindow;
using protocol::kMonitorReader;
using protocol::record_topic;
using protocol::sample_topic;
using protocol::status_topic;
using transport::kNotMatched;
using transport::publish_consumed;
using transport::publish_control;
using transport::publish_status;
using transport::CreditReporter;
using protocol::to_string;
using runtime::Failure;
using runtime::kIdleWait;
using runtime::stop_requested;
using transport::Clock;
using transport::Dds;
using transport::Notifier;
namespace dds = eprosima::fastdds::dds;

namespace {
namespace fs = std::filesystem;
using Clock_t = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;
const ReturnCode_t kOk = ReturnCode_t::RETCODE_OK;
/// When this process started: "ready after" counts loading, DDS set-up and discovery.
const Clock_t::time_point g_process_start = Clock_t::now();
/// Realtime: with nothing complete to write, the monitor sleeps this long instead of waking at
/// each record that arrives. Agents send records at most every 100 ms, so 100 agents send some
/// 1,000 messages a second, and woken by each the monitor would poll its 100 readers up to a
/// thousand times a second (docs/performance.md#standby-grandparents). It only delays rows that
/// are written 100 ms late anyway; lockstep keeps waking at once (credits pace the agents).
constexpr std::chrono::milliseconds kRealtimeBatch{10};
/// Lockstep: with nothing complete to write, the longest wait for the next record. A record
/// that arrives wakes the monitor at once; the timeout only bounds how late the live view's next
/// frame (LiveView::interval: 250 ms in a terminal) is drawn, so it is short beside a frame.
constexpr std::chrono::milliseconds kLockstepWait{20};
}  // namespace

struct Monitor::Impl {
  explicit Impl(const MonitorOptions& o)
      : o_(o), s_(scenario::load_scenario(o.scenario)), codec_(s_) {
    plans_ = scenario::plan_formation(s_);  // refuse a design that cannot hold before starting
    dir_ = o.out.empty() ? "out/" + s_.name : o.out;
    view_ = std::make_unique<LiveView>(s_, !o.plain && ::isatty(STDOUT_FILENO),
                                       o.clock == Clock::kLockstep ? "lockstep" : "realtime",
                                       o.dds.run);
    if (o.http_control && o.clock == Clock::kRealtime)
      // A switch is scheduled 1 s of wall time ahead: every agent has it long before.
      control_ = std::make_unique<LiveControl>(
          s_, std::llround(o.rate / s_.dt), [this](const std::string& uav, const std::string& to, std::int64_t step) {
            publish_control(control_w_, msg::RUN_SWITCH, "operator", uav, to, step);
            std::cout << "operator: " << uav << " to follow " << to << " from step " << step << '\n' << std::flush;
          });
    if (!o.http.empty())
      web_ = std::make_unique<WebFeed>(
          s_, o.http, o.http_keep, o.clock == Clock::kLockstep ? "lockstep" : "realtime",
          control_ ? web::CommandHandler([this](const std::string& body) { return control_->request(body); })
                   : web::CommandHandler());
    dds_ = std::make_unique<Dds>(read_only_ ? attached_participant(o.dds, s_.formation, o.dds.participant_id)
                                            : for_participant(o.dds, s_.formation, "monitor"),
                                 read_only_ ? "wingman-monitor (attached)" : "wingman-monitor");
    // Read-only: no writer at all, best-effort readers (docs/distributed.md#attaching-a-monitor).
    const auto how = read_only_ ? transport::Reading::kBestEffort : transport::Reading::kReliable;
    if (!read_only_) status_w_ = dds_->status_writer("");
    if (!read_only_) control_w_ = dds_->control_writer();
    control_r_ = dds_->control_reader(&notifier_);  // reliable: a late joiner's history (read_best_effort)
    boundary_.control_from(o.dds.control_from);  // the launcher and this monitor
    const auto n = s_.formation.size();
    readers_.resize(n);
    queues_.resize(n);
    state_.assign(n, msg::AGENT_STARTING);
    seen_.assign(n, false);
    next_.assign(n, 0);
    last_.resize(n);
    through_.assign(n, -1);
    status_step_.assign(n, -1);
    last_outside_.assign(n, -1);
    for (topology::UavIndex i = 0; i < n; ++i) {
      readers_[i] = dds_->record_reader(s_.formation.uav(i).id, o.clock, &notifier_, how);
      status_r_.push_back(dds_->status_reader(s_.formation.uav(i).id, &notifier_));
    }
    if (o.clock == Clock::kLockstep && !o.attach)  // an attached monitor holds no producer back
      for (topology::UavIndex i = 0; i < n; ++i) {
        const std::string& id = s_.formation.uav(i).id;
        credits_.emplace_back(dds_->consumed_writer(id, kMonitorReader), kMonitorReader, id, s_.steps,
                              codec_.max_batch(s_.record_every));
      }
  }

  int run() {
    const auto t0 = g_process_start;
    publish_status(status_w_, "monitor", msg::AGENT_STARTING, -1);
    sim::RunInfo info;
    info.controller = sim::controller_name(plans_);
    info.mode = o_.clock == Clock::kLockstep ? "lockstep" : "realtime";
    info.steps = s_.steps;
    const std::unique_ptr<sim::TrajectoryWriter> writer = records_writer(s_, o_, dir_);
    const bool records = writer != nullptr;
    sim::FormationTracker tracker(s_);
    int code = runtime::code(runtime::Exit::kFailed);
    try {
      if (o_.attach) join(writer.get(), info);
      if (!o_.attach) wait_for_agents();
      if (!o_.attach) publish_control(control_w_, msg::RUN_START);
      started_ = true;
      publish_status(status_w_, "monitor", msg::AGENT_RUNNING, -1);
      // Attached: the run's wall clock started joined_ steps ago (what --http-control steers by).
      start_ = Clock_t::now() - std::chrono::duration_cast<Clock_t::duration>(
                                    std::chrono::duration<double>(static_cast<double>(joined_) * s_.dt / o_.rate));
      steer(true);
      view_->begin();
      if (!o_.attach)
        std::cout << s_.name << ": all " << s_.formation.size() << " UAVs ready after "
                  << std::chrono::duration<double>(start_ - t0).count() << " s; started ("
                  << info.mode << ", run " << o_.dds.run << ", domain " << o_.dds.domain << ")\n"
                  << std::flush;
      follow(writer.get(), tracker, info);
      steer(false);
      info.last_step = s_.steps;
      wait_done(std::chrono::seconds(2));
      code = runtime::code(tracker.all_converged() ? runtime::Exit::kOk : runtime::Exit::kNotConverged);
      if (unplanned_ > 0) code = runtime::code(runtime::Exit::kUnplannedLoss);
      if (!info.record_gaps.empty()) code = runtime::code(runtime::Exit::kRecordsMissing);
    } catch (const std::exception& e) {
      steer(false);
      if (read_only_ && stop_requested() && started_) {  // Ctrl-C: an attached monitor leaves
        info.detached = true;
        code = runtime::code(runtime::Exit::kOk);
        std::cout << detached_line(o_.dds.run, joined_, std::max(info.last_step, joined_), s_.dt) << '\n';
      } else {
        info.error = e.what();
        publish_control(control_w_, msg::RUN_STOP, info.error);
        std::cerr << "error: " << info.error << '\n';
      }
    }
    info.wall_time_s = std::chrono::duration<double>(Clock_t::now() - t0).count();
    sim::fill_links(links_.outcome(), info);
    info.unplanned_losses = unplanned_;
    try {
      if (writer) writer->finish();  // what was recorded so far is kept
      if (records)
        util::write_file_atomic((fs::path(dir_) / "summary.json").string(),
                                sim::summary_json(s_, info, tracker.tracking()));
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << '\n';
      code = runtime::code(runtime::Exit::kFailed);
    }
    if (!o_.write_events.empty()) {
      try {
        write_events(info);
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
        code = runtime::code(runtime::Exit::kFailed);
      }
    }
    if (info.error.empty() && started_) std::cout << sim::final_table(s_, info, tracker.tracking());
    if (boundary_.dropped() > 0) std::cerr << "warning: " << boundary_.summary() << '\n';
    if (records) std::cout << "wrote " << dir_ << "/trajectory.csv, " << dir_ << "/summary.json\n" << std::flush;
    if (unplanned_ > 0 && started_)
      std::cerr << "warning: " << unplanned_
                << " UAV(s) lost without a plan; their followers flew on (see the events in "
                << dir_ << "/summary.json)\n";
    publish_status(status_w_, "monitor", code == runtime::code(runtime::Exit::kFailed) ? msg::AGENT_FAILED : msg::AGENT_DONE, s_.steps,
                   info.error);
    // A STOP must reach the agents before we leave. After a run that completed there is nothing
    // to deliver (every agent took START, or it could not have finished), and the wait would
    // only wait, for 2 s, on the readers of agents that have already left without acknowledging
    // START (short runs; their removal travels slowly through a Discovery Server).
    if (!info.error.empty() && control_w_) control_w_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    if (web_ && !info.detached) web_->finish(info.error, [] { return stop_requested(); });
    return code;
  }

  /// --http-control: what the live control judges a request by (running: between START and
  /// the last step).
  void steer(bool running) {
    if (!control_) return;
    const auto n = s_.formation.size();
    std::vector<std::optional<topology::UavIndex>> leaders(n);
    std::vector<bool> lost(n);
    for (topology::UavIndex i = 0; i < n; ++i) {
      if (s_.formation.uav(i).leader) leaders[i] = links_.leader(i);
      lost[i] = links_.lost_at(i) >= 0;
    }
    const double wall = std::chrono::duration<double>(Clock_t::now() - start_).count();
    control_->update(running, static_cast<std::int64_t>(wall * o_.rate / s_.dt), leaders, lost, through_);
  }

  /// --write-events: the run's operator switches, at the steps they took, as an events file
  /// (`wingman sim SCENARIO --events FILE` flies the same leader choices at the same steps).
  void write_events(const sim::RunInfo& info) const {
    std::string text = "# The operator's live re-parentings of a wingman run of " + s_.path + " (" + info.mode +
                       ", run " + o_.dds.run + "), at the steps they took effect.\n# Replay: wingman sim " +
                       s_.path + " --events " + o_.write_events + "\ndescription: operator events of run " +
                       o_.dds.run + "\nevents:";
    std::size_t n = 0;
    for (const auto& e : links_.outcome().events) {
      if (e.kind != "switch" || e.cause != "operator") continue;
      // 12 significant digits: 14.7, not 14.700000000000001 (the loader rounds to the step).
      char t[64];
      std::snprintf(t, sizeof t, "%.12g", static_cast<double>(e.step) * s_.dt);
      text += "\n  - {at: " + std::string(t) + " s, switch: " + e.uav + ", to: " + e.to + ", by: operator}";
      ++n;
    }
    text += n == 0 ? " []\n" : "\n";
    util::write_file_atomic(o_.write_events, text);
    std::cout << "wrote " << o_.write_events << " (" << n << " operator event(s))\n" << std::flush;
  }

  void check_signal() {
    if (stop_requested()) throw Failure("interrupted");
  }

  /// Reads statuses and control; throws on a failed agent or a STOP.
  void poll_status(bool running) {
    msg::AgentStatus st;
    dds::SampleInfo info;
    for (topology::UavIndex i = 0; i < status_r_.size(); ++i) {
      const std::string& id = s_.formation.uav(i).id;
      const std::string topic = status_topic(id);
      while (status_r_[i]->take_next_sample(&st, &info) == kOk) {
        if (!info.valid_data) continue;
        const Verdict v = check_status(st, id, s_.steps);
        if (v || !boundary_.from_writer(topic, info)) {
          if (v) boundary_.reject(topic, info, v);
          continue;
        }
        boundary_.accept(topic, info);
        seen_[i] = true;
        state_[i] = st.state();
        status_step_[i] = st.step();
        const std::string reason = st.reason().to_string();
        const std::string stopped = "stopped: ";
        // Interrupted ourselves (Ctrl-C reaches the agents too, or the launcher forwards it):
        // that is the cause, not the agent that said so first (seen under load).
        if (st.state() == msg::AGENT_FAILED) check_signal();
        if (st.state() == msg::AGENT_FAILED && reason.rfind(stopped, 0) == 0)
          throw Failure(reason.substr(stopped.size()));  // it obeyed a STOP: report the cause
        if (st.state() == msg::AGENT_FAILED)
          throw Failure("UAV " + id + " failed" +
                        (st.step() >= 0 ? " after step " + std::to_string(st.step()) : "") + ": " +
                        reason);
      }
    }
    msg::RunControl c;
    while (control_r_->take_next_sample(&c, &info) == kOk) {
      if (!info.valid_data || !boundary_.from_run(c, info)) continue;
      if (const Verdict v = check_control(c, s_.formation)) {
        boundary_.reject(protocol::control_topic(), info, v);
        continue;
      }
      if (c.command() == msg::RUN_LOST) lost_notice(c.uav().to_string(), c.reason().to_string());
      if (c.command() == msg::RUN_STOP && c.reason().size() > 0 &&
          (!control_w_ || info.sample_identity.writer_guid() != control_w_->guid()))
        throw Failure(c.reason().to_string());
    }
    if (!running) return;
    for (topology::UavIndex i = 0; i < readers_.size(); ++i) {
      if (next_[i] > s_.steps) continue;
      dds::LivelinessChangedStatus live;
      readers_[i]->get_liveliness_changed_status(live);
      if (live.not_alive_count > 0 && live.alive_count == 0)
        throw Failure("UAV " + s_.formation.uav(i).id +
                      " vanished after step " + std::to_string(through_[i]) +
                      " (its DDS writer is no longer alive: the agent died or lost the network)");
    }
  }

  /// After the last record: stay (at most `timeout`) until every agent has said DONE, so that
  /// an agent's wait for its DONE to be acknowledged ends at once instead of waiting for the
  /// monitor's participant to vanish (slow through a Discovery Server).
  void wait_done(std::chrono::seconds timeout) {
    const auto deadline = Clock_t::now() + timeout;
    while (Clock_t::now() < deadline) {
      poll_status(false);
      bool all = true;
      for (topology::UavIndex i = 0; i < state_.size(); ++i)
        all = all && (state_[i] == msg::AGENT_DONE || links_.lost_at(i) >= 0);
      if (all) return;
      notifier_.wait_for(kIdleWait);
    }
  }

  void wait_for_agents() {
    const auto deadline = Clock_t::now() + o_.start_timeout;
    auto next_report = Clock_t::now() + std::chrono::seconds(5);
    // Lockstep: whose records have matched once. A short run can end before every UAV's status
    // and match have reached us at once (through a lossy link), and an agent that has left
    // unmatches; it wrote nothing before our hello and left only once we had acknowledged all.
    std::vector<bool> matched_once(s_.formation.size(), false);
    for (;;) {
      check_signal();
      poll_status(false);
      // A UAV whose agent died before START (the launcher's RUN_LOST) can never be ready: say
      // so now, not after the start timeout (e.g. every agent refusing a bad option).
      for (const auto& e : links_.events())
        if (e.kind == "lost")
          throw Failure("UAV " + e.uav + " was lost before the run started (" + e.cause +
                        "); its log says why");
      std::vector<topology::UavIndex> missing;
      for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
        dds::SubscriptionMatchedStatus m;
        readers_[i]->get_subscription_matched_status(m);
        // In lockstep an agent starts once it is ready: running, done or lost (as planned)
        // count as ready too.
        const bool up = state_[i] == msg::AGENT_READY || state_[i] == msg::AGENT_RUNNING ||
                        state_[i] == msg::AGENT_DONE || state_[i] == msg::AGENT_LOST;
        // Lockstep: our side of its records matched, we say hello (an agent writes nothing
        // before every reader of its has, CreditReporter).
        if (m.current_count >= 1 && !credits_.empty()) credits_[i].hello();
        if (m.current_count >= 1 && o_.clock == Clock::kLockstep) matched_once[i] = true;
        if (!up || (m.current_count < 1 && !matched_once[i])) missing.push_back(i);
      }
      if (missing.empty()) return;
      if (Clock_t::now() > next_report) {
        std::cout << "waiting for " << missing.size()
                  << " UAV(s): " << not_ready_text(s_.formation, missing, seen_, state_) << '\n' << std::flush;
        next_report += std::chrono::seconds(5);
      }
      if (Clock_t::now() > deadline)
        throw Failure("not ready after " + std::to_string(o_.start_timeout.count()) +
                      " s: " + not_ready_text(s_.formation, missing, seen_, state_));
      notifier_.wait_for(kIdleWait);
    }
  }

  /// --attach: waits (bounded by --start-timeout) until every UAV still flying has sent records
  /// (a UAV that left before is absent from then on); the records begin at the first recorded
  /// step all of them hold (join_step). --take-over: after the last step its predecessor wrote,
  /// marking the recorded steps in between as a gap.
  void join(sim::TrajectoryWriter* writer, sim::RunInfo& info) {
    const auto deadline = Clock_t::now() + o_.start_timeout;
    const auto absent_now = [&](std::size_t i) { return links_.lost_at(i) >= 0; };
    for (bool all = false; !all;) {
      check_signal();
      poll_status(false);
      std::string missing;
      for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
        if (state_[i] == msg::AGENT_LOST && !absent_now(i))
          links_.lose(i, status_step_[i] + 1, "left the formation before this monitor attached");
        while (!absent_now(i) && queues_[i].empty() && take(i)) {
        }
        if (absent_now(i) || !queues_[i].empty()) continue;
        if (state_[i] == msg::AGENT_DONE || state_[i] == msg::AGENT_FAILED)
          throw Failure("attached too late: UAV " + s_.formation.uav(i).id + " has ended");
        missing += (missing.empty() ? "" : ", ") + s_.formation.uav(i).id;
      }
      all = missing.empty();
      if (!all && Clock_t::now() > deadline)
        throw Failure("attached to run " + o_.dds.run + ", but no records after " +
                      std::to_string(o_.start_timeout.count()) + " s from " + missing);
      if (!all) notifier_.wait_for(kIdleWait);
    }
    const std::int64_t through = writer ? writer->continued_through() : -1;
    const std::int64_t first_missing = through < 0 ? 0 : next_recorded(through);
    if (read_only_) read_best_effort(*dds_, s_.formation, status_r_, control_r_, &notifier_);
    joined_ = join_step(queues_, o_.take_over ? first_missing : 0, absent_now);
    for (auto& n : next_) n = std::max(n, joined_);
    last_progress_ = Clock_t::now();
    if (o_.take_over)
      mark_gap(*writer, info, first_missing, joined_, s_.formation.size(),
               [&](std::size_t i) { return !absent(i, first_missing); });
    else
      info.records_from = joined_;
    std::cout << attached_line(s_.name, o_, joined_, s_.dt, through) << std::flush;
  }

  /// The recorded step after step k; s_.steps + 1 after the last one.
  std::int64_t next_recorded(std::int64_t k) const {
    if (k >= s_.steps) return s_.steps + 1;
    return std::min(s_.steps, (k / s_.record_every + 1) * s_.record_every);
  }

  /// Realtime: queues `from` again as UAV i's record of step next_[i] (its sample did not come)
  /// and moves on to the next recorded step; counted in held_steps.
  void hold(topology::UavIndex i, const core::Sample& from) {
    core::Sample h = from;
    h.step = next_[i];
    h.t = static_cast<double>(h.step) * s_.dt;
    queues_[i].push_back(std::move(h));
    next_[i] = next_recorded(next_[i]);
    ++held_;
  }

  /// Takes one record message of UAV i into its queue; false when none was available. A message
  /// that fails the checks is dropped and named (boundary_); one that passes is queued (its
  /// recorded steps, its events) and credited.
  bool take(topology::UavIndex i) {
    dds::SampleInfo info;
    if (readers_[i]->take_next_sample(&in_, &info) != kOk) return false;
    if (!info.valid_data) return true;
    const std::string topic = record_topic(s_.formation.uav(i).id);
    boundary_.check_matched(topic, readers_[i]);
    const std::optional<Verdict> v = verdict(i, info, topic);
    if (!v) return true;  // not from the writer we matched: dropped, already named
    if (*v) {
      boundary_.reject(topic, info, *v);
      return true;
    }
    boundary_.accept(topic, info);
    queue_steps(i);
    report_events(i);
    links_.no_reference_steps(i, in_.no_reference_steps());
    const std::int64_t span = in_.through() - through_[i];
    through_[i] = std::max(through_[i], in_.through());
    last_outside_[i] = in_.last_outside();
    if (!credits_.empty() && span > 0) credits_[i].taken(through_[i], static_cast<std::size_t>(span));
    last_progress_ = Clock_t::now();
    return true;
  }

  /// The checks of the record message in_ of UAV i: its content (check_records) and, in
  /// lockstep, its sequence. Nullopt when it comes from another writer than the one matched
  /// (boundary_ names it).
  std::optional<Verdict> verdict(topology::UavIndex i, const dds::SampleInfo& info,
                                 const std::string& topic) {
    const std::string& id = s_.formation.uav(i).id;
    Verdict v = check_records(in_, id, {&codec_, s_.dt, s_.steps, &s_.formation}, s_.record_every);
    if (!v && !boundary_.from_writer(topic, info)) return std::nullopt;
    // Lockstep loses nothing: the first recorded step is the next one expected, and `through`
    // never goes back. Realtime may skip (held over) or repeat (skipped in queue_steps).
    if (!v && strict_ &&
        ((!in_.steps().empty() && in_.steps().front() != next_[i]) || in_.through() < through_[i]))
      v = {"sequence", "records of steps from " +
                           (in_.steps().empty() ? std::string("(none)") : std::to_string(in_.steps().front())) +
                           " through " + std::to_string(in_.through()) + ", expected step " +
                           std::to_string(next_[i]) + " next"};
    return v;
  }

  /// Queues the recorded steps of in_ (a checked message of UAV i) that are new, one sample per
  /// recorded step: realtime holds the previous sample over a gap.
  void queue_steps(topology::UavIndex i) {
    const std::string& id = s_.formation.uav(i).id;
    for (std::size_t r = 0; r < in_.steps().size(); ++r) {
      const std::int64_t step = in_.steps()[r];
      if (step > next_[i] && joined_ < 0) next_[i] = step;  // attaching: it starts where it is
      if (step < next_[i]) continue;
      if (step > next_[i]) {
        if (strict_)
          throw Failure("UAV " + id + " sent step " + std::to_string(step) +
                        ", expected step " + std::to_string(next_[i]));
        // Realtime: hold the previous sample over the gap (before the first one: this one), so
        // that the queue stays one sample per recorded step. Skipping the gap when the queue is
        // empty would pair later samples with earlier rows and, at the end, leave the frontier
        // waiting for steps already passed: the monitor would never finish.
        core::Sample fill;
        if (next_[i] == 0) codec_.read(in_.values(), r, step, fill);
        const core::Sample& over = next_[i] == 0 ? fill : last_[i];
        while (next_[i] < step) hold(i, over);
      }
      if (!s_.recorded(step))
        throw Failure("UAV " + id + " sent step " + std::to_string(step) +
                      " as a record, but it is not a recorded step");
      core::Sample x;
      codec_.read(in_.values(), r, step, x);
      last_[i] = x;
      queues_[i].push_back(std::move(x));
      next_[i] = next_recorded(step);
    }
  }

  /// The events in in_ (a checked message of UAV i): into the monitor's link model (which
  /// rejects one that contradicts the rule: the run fails) and printed.
  void report_events(topology::UavIndex i) {
    for (const auto& m : in_.events()) {
      reference::Event e;
      e.step = m.step();
      e.t = static_cast<double>(e.step) * s_.dt;
      e.kind = m.kind().to_string();
      e.uav = s_.formation.uav(i).id;
      e.from = m.from().to_string();
      e.to = m.to().to_string();
      e.cause = m.cause().to_string();
      try {
        links_.report(i, e);
      } catch (const std::invalid_argument& bad) {
        throw Failure(bad.what());
      }
      std::cout << "event: " << reference::to_string(e) << '\n' << std::flush;
    }
  }

  /// What the live view shows of each UAV.
  std::vector<LiveUav> live_uavs() const {
    std::vector<LiveUav> v(s_.formation.size());
    for (topology::UavIndex i = 0; i < v.size(); ++i) {
      switch (state_[i]) {
        case msg::AGENT_STARTING: v[i].state = LiveUav::State::kStarting; break;
        case msg::AGENT_READY: v[i].state = LiveUav::State::kReady; break;
        case msg::AGENT_RUNNING: v[i].state = LiveUav::State::kRunning; break;
        case msg::AGENT_DONE: v[i].state = LiveUav::State::kDone; break;
        case msg::AGENT_FAILED: v[i].state = LiveUav::State::kFailed; break;
        case msg::AGENT_LOST: v[i].state = LiveUav::State::kLost; break;
      }
      for (Eigen::Index c = 0; c < last_[i].gain_norm.size(); ++c)
        v[i].gain_norm = std::max(v[i].gain_norm, last_[i].gain_norm[c]);
      if (s_.formation.uav(i).leader) v[i].leader = links_.leader(i);
      if (links_.lost_at(i) >= 0) v[i].state = LiveUav::State::kLost;
    }
    return v;
  }

  /// UAV i has left the formation by recorded step k.
  bool absent(topology::UavIndex i, std::int64_t k) const { return links_.absent(i, k); }

  /// The launcher saw UAV `id` die without a plan: what it sent is all there will be.
  void lost_notice(const std::string& id, const std::string& why) {
    const auto i = s_.formation.find(id);
    if (!i || links_.lost_at(*i) >= 0) return;
    while (take(*i)) {
    }
    ++unplanned_;
    const reference::Event& e = links_.lose(*i, through_[*i] + 1, why);
    std::cout << "event: " << reference::to_string(e) << '\n' << std::flush;
  }

  /// The samples of the recorded step being written, as the reference rule's SampleSource:
  /// each UAV's record of that step (null once it has left), and its newest record.
  struct RecordedSamples final : reference::SampleSource {
    const std::vector<const core::Sample*>& step;
    const std::vector<core::Sample>& last;
    RecordedSamples(const std::vector<const core::Sample*>& s, const std::vector<core::Sample>& l)
        : step(s), last(l) {}
    const core::Sample* at(topology::UavIndex c, std::int64_t) const override { return step[c]; }
    const core::Sample* newest(topology::UavIndex c) const override { return &last[c]; }
    const core::Sample* last_recorded(topology::UavIndex c) const override { return &last[c]; }
  };

  void follow(sim::TrajectoryWriter* writer, sim::FormationTracker& tracker, sim::RunInfo& info) {
    const auto n = s_.formation.size();
    std::vector<const core::Sample*> samples(n), refs(n, nullptr);
    const RecordedSamples recorded(samples, last_);
    last_progress_ = Clock_t::now();
    const auto interval = view_->interval();
    auto next_print = Clock_t::now() + interval;
    std::int64_t k = std::max<std::int64_t>(joined_, 0);
    while (k <= s_.steps) {
      check_signal();
      poll_status(true);
      steer(true);
      // Take only from the UAVs that hold the frontier back: the others stay in DDS, so their
      // writers feel the back-pressure and memory stays bounded.
      bool took = false;
      for (topology::UavIndex i = 0; i < n; ++i)
        if (queues_[i].empty() && !absent(i, k)) took = take(i) || took;
      auto complete = [&] {
        for (topology::UavIndex i = 0; i < n; ++i)
          if (queues_[i].empty() && !absent(i, k)) return false;
        return true;
      };
      bool all = complete();
      // k runs over the recorded steps only: that is all the monitor receives.
      while (all && k <= s_.steps) {
        for (topology::UavIndex i = 0; i < n; ++i)
          samples[i] = absent(i, k) ? nullptr : &queues_[i].front();
        for (topology::UavIndex i = 0; i < n; ++i) {
          if (!s_.formation.uav(i).leader) continue;
          const topology::UavIndex l = links_.leader_at(i, k);
          refs[i] = reference::tracked_against(l, k, absent(l, k), recorded);
        }
        tracker.observe_against(k, samples, refs, &last_outside_);
        if (writer) writer->write(k, samples);
        if (web_) web_->observe(k, samples, refs, state_, links_.events());
        info.last_step = k;
        for (topology::UavIndex i = 0; i < n; ++i)
          if (samples[i]) queues_[i].pop_front();
        k = next_recorded(k);
        all = complete();
      }
      if (Clock_t::now() >= next_print) {
        view_->show(info.last_step + 1, tracker.tracking(), live_uavs(), links_.events());
        // Realtime: a monitor that dies loses at most a frame's rows (its replacement continues).
        if (writer && o_.clock == Clock::kRealtime) writer->flush();
        next_print = Clock_t::now() + interval;
      }
      if (k > s_.steps) break;
      if (!took && !all) {
        // A UAV that is done but whose last samples never came: realtime holds its last sample
        // to the end (and counts it); lockstep cannot lose data, so that is an error.
        for (topology::UavIndex i = 0; i < n; ++i) {
          if (!queues_[i].empty() || absent(i, k) || state_[i] != msg::AGENT_DONE || take(i)) continue;
          if (strict_ || next_[i] == 0)
            throw Failure("UAV " + s_.formation.uav(i).id + " is done but its samples from step " +
                          std::to_string(next_[i]) + " on never arrived");
          // It is done: nothing more will come. Hold its last sample over every step left at
          // once (one a round would cost a round's sleep per recorded step: minutes for a long
          // lost tail).
          while (next_[i] <= s_.steps) hold(i, last_[i]);
          last_progress_ = Clock_t::now();
        }
        if (Clock_t::now() - last_progress_ > o_.stall_timeout) {
          std::vector<std::string> waiting;
          for (topology::UavIndex i = 0; i < n; ++i)
            if (queues_[i].empty() && !absent(i, k)) waiting.push_back(s_.formation.uav(i).id);
          throw Failure("no progress for " + std::to_string(o_.stall_timeout.count()) + " s; waiting for step " +
                        std::to_string(k) + " of " + std::to_string(waiting.size()) + " UAV(s): " +
                        util::abbreviated_list(waiting));
        }
        if (o_.clock == Clock::kRealtime)
          std::this_thread::sleep_for(kRealtimeBatch);  // see kRealtimeBatch
        else
          notifier_.wait_for(kLockstepWait);
      }
    }
    info.held_steps = held_;
  }

  MonitorOptions o_;
  /// --attach without --take-over: reads only (best effort), writes nothing to DDS
  const bool read_only_ = o_.attach && !o_.take_over;
  /// Lockstep loses nothing: a step missing or out of order is an error (an attached monitor
  /// reads best effort and holds over what it misses, as realtime does)
  const bool strict_ = o_.clock == Clock::kLockstep && !o_.attach;
  /// --attach: the step the records begin at (-1: not joined yet); 0 otherwise
  std::int64_t joined_ = o_.attach ? -1 : 0;
  std::vector<std::int64_t> status_step_;  ///< per UAV: the step of its last status
  scenario::Scenario s_;
  SampleCodec codec_;
  std::vector<scenario::UavPlan> plans_;
  std::string dir_;
  Notifier notifier_;
  std::unique_ptr<Dds> dds_;
  dds::DataWriter* status_w_ = nullptr;
  std::vector<dds::DataReader*> status_r_;  ///< per UAV: wingman/status/<uav>
  Boundary boundary_;                      ///< what the monitor drops of what it takes
  dds::DataWriter* control_w_ = nullptr;
  bool started_ = false;  ///< START published
  dds::DataReader* control_r_ = nullptr;
  std::vector<CreditReporter> credits_;  ///< lockstep: per UAV
  std::vector<dds::DataReader*> readers_;
  std::vector<core::RingQueue<core::Sample>> queues_;
  std::vector<msg::AgentState> state_;
  std::vector<bool> seen_;
  std::vector<std::int64_t> next_;
  std::vector<core::Sample> last_;  ///< newest sample of each UAV (realtime hold)
  msg::UavRecords in_;
  std::vector<std::int64_t> through_;       ///< per UAV: steps covered by its records so far
  std::vector<std::int64_t> last_outside_;  ///< per follower: its own tracking (UavRecords)
  Clock_t::time_point start_, last_progress_;
  reference::ReportedLinks links_{s_};      ///< the links as the agents report them
  std::size_t unplanned_ = 0;               ///< UAVs lost without a plan (launcher's notices)
  std::unique_ptr<LiveView> view_;
  std::unique_ptr<LiveControl> control_;  ///< --http-control
  std::unique_ptr<WebFeed> web_;    ///< --http
  std::int64_t held_ = 0;
};


Monitor::Monitor(const MonitorOptions& o) : impl_(std::make_unique<Impl>(o)) {}
Monitor::~Monitor() = default;
int Monitor::run() { return impl_->run(); }

}  // namespace wingman::monitor
