// wingman-monitor: watches a formation over DDS. Checks that exactly the topology's UAVs take
// part, starts the run once every agent is READY, tracks every follower against its nominal
// leader and the lead, prints progress and the final table, and writes the same
// trajectory.csv and summary.json as `wingman sim`.
//
// Exit codes: 0 converged; 1 ran to the end but did not converge; 2 a UAV failed, vanished or
// never appeared, invalid input, or interrupted.
#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdlib>
#include <sstream>

#include <CLI/CLI.hpp>
#include <csignal>
#include <deque>
#include <filesystem>
#include <iostream>
#include <set>
#include <spdlog/spdlog.h>

#include "wingman/agents/dds.h"
#include "wingman/agents/options.h"
#include "wingman/sim/sim.h"
#include "wingman/util/process.h"

namespace {

using namespace wingman;
using namespace wingman::agents;
namespace fdds = eprosima::fastdds::dds;
namespace fs = std::filesystem;
using Clock_t = std::chrono::steady_clock;
using eprosima::fastrtps::types::ReturnCode_t;

volatile std::sig_atomic_t g_stop = 0;
/// When this process started: "ready after" counts loading, DDS set-up and discovery.
const Clock_t::time_point g_process_start = Clock_t::now();
void on_signal(int) { g_stop = 1; }

struct Failure : std::runtime_error {
  using std::runtime_error::runtime_error;
};

class Monitor {
 public:
  explicit Monitor(const AgentOptions& o)
      : o_(o), s_(scenario::load_scenario(o.scenario)), codec_(s_) {
    plans_ = scenario::plan_formation(s_);  // refuse a design that cannot hold before starting
    dir_ = o.out.empty() ? "out/" + s_.name : o.out;
    live_ = !o.plain && ::isatty(STDOUT_FILENO);
    dds_ = std::make_unique<Dds>(o.dds, "wingman-monitor");
    status_w_ = dds_->status_writer();
    status_r_ = dds_->status_reader(&notifier_);
    control_w_ = dds_->control_writer();
    control_r_ = dds_->control_reader(&notifier_);
    const auto n = s_.formation.size();
    readers_.resize(n);
    queues_.resize(n);
    state_.assign(n, msg::AGENT_STARTING);
    seen_.assign(n, false);
    next_.assign(n, 0);
    last_.resize(n);
    through_.assign(n, -1);
    last_outside_.assign(n, -1);
    for (topology::UavIndex i = 0; i < n; ++i)
      readers_[i] = dds_->record_reader(s_.formation.uav(i).id, o.clock, &notifier_);
    if (o.clock == Clock::kLockstep)
      for (topology::UavIndex i = 0; i < n; ++i) {
        const std::string& id = s_.formation.uav(i).id;
        credits_.emplace_back(dds_->consumed_writer(id), "monitor", id, s_.steps);
      }
  }

  int run() {
    const auto t0 = g_process_start;
    publish_status(status_w_, "monitor", msg::AGENT_STARTING, -1);
    sim::RunInfo info;
    info.controller = sim::controller_name(plans_);
    info.mode = o_.clock == Clock::kLockstep ? "lockstep" : "realtime";
    info.steps = s_.steps;
    fs::create_directories(dir_);
    sim::TrajectoryWriter writer(s_, (fs::path(dir_) / "trajectory.csv").string());
    sim::FormationTracker tracker(s_);
    int code = 2;
    try {
      wait_for_agents();
      publish_control(control_w_, msg::RUN_START);
      publish_status(status_w_, "monitor", msg::AGENT_RUNNING, -1);
      start_ = Clock_t::now();
      if (live_) std::cout << "\x1b[2J";
      std::cout << s_.name << ": all " << s_.formation.size() << " UAVs ready after "
                << std::chrono::duration<double>(start_ - t0).count() << " s; started ("
                << info.mode << ", run " << o_.dds.run << ", domain " << o_.dds.domain << ")\n"
                << std::flush;
      follow(writer, tracker, info);
      info.last_step = s_.steps;
      wait_done(std::chrono::seconds(2));
      code = tracker.all_converged() ? 0 : 1;
    } catch (const std::exception& e) {
      info.error = e.what();
      publish_control(control_w_, msg::RUN_STOP, info.error);
      std::cerr << "error: " << info.error << '\n';
    }
    info.wall_time_s = std::chrono::duration<double>(Clock_t::now() - t0).count();
    try {
      writer.finish();  // what was recorded so far is kept
      util::write_file_atomic((fs::path(dir_) / "summary.json").string(),
                              sim::summary_json(s_, info, tracker.tracking()));
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << '\n';
      code = 2;
    }
    if (info.error.empty()) std::cout << sim::final_table(s_, info, tracker.tracking());
    std::cout << "wrote " << dir_ << "/trajectory.csv, " << dir_ << "/summary.json\n" << std::flush;
    publish_status(status_w_, "monitor", code == 2 ? msg::AGENT_FAILED : msg::AGENT_DONE, s_.steps,
                   info.error);
    control_w_->wait_for_acknowledgments(eprosima::fastrtps::Duration_t(2, 0));
    return code;
  }

 private:
  void check_signal() {
    if (g_stop) throw Failure("interrupted");
  }

  /// Reads statuses and control; throws on a failed agent, an unknown UAV, or a STOP.
  void poll_status(bool running) {
    msg::AgentStatus st;
    fdds::SampleInfo info;
    while (status_r_->take_next_sample(&st, &info) == ReturnCode_t::RETCODE_OK) {
      const std::string id = st.uav().to_string();
      if (!info.valid_data || id == "monitor") continue;
      const auto i = s_.formation.find(id);
      if (!i)
        throw Failure("UAV '" + id + "' takes part in run " + o_.dds.run +
                      " but is not in the topology " + s_.topology_path);
      seen_[*i] = true;
      state_[*i] = st.state();
      const std::string reason = st.reason().to_string();
      const std::string stopped = "stopped: ";
      if (st.state() == msg::AGENT_FAILED && reason.rfind(stopped, 0) == 0)
        throw Failure(reason.substr(stopped.size()));  // it obeyed a STOP: report the cause
      if (st.state() == msg::AGENT_FAILED)
        throw Failure("UAV " + id + " failed" +
                      (st.step() >= 0 ? " after step " + std::to_string(st.step()) : "") + ": " +
                      st.reason().to_string());
    }
    msg::RunControl c;
    while (control_r_->take_next_sample(&c, &info) == ReturnCode_t::RETCODE_OK)
      if (info.valid_data && c.command() == msg::RUN_STOP && c.reason().size() > 0 &&
          info.sample_identity.writer_guid() != control_w_->guid())
        throw Failure(c.reason().to_string());
    if (!running) return;
    for (topology::UavIndex i = 0; i < readers_.size(); ++i) {
      if (next_[i] > s_.steps) continue;
      fdds::LivelinessChangedStatus live;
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
      if (std::all_of(state_.begin(), state_.end(), [](auto st) { return st == msg::AGENT_DONE; })) return;
      notifier_.wait_for(std::chrono::milliseconds(20));
    }
  }

  void wait_for_agents() {
    const auto deadline = Clock_t::now() + o_.start_timeout;
    auto next_report = Clock_t::now() + std::chrono::seconds(5);
    for (;;) {
      check_signal();
      poll_status(false);
      std::vector<std::string> missing;
      for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
        fdds::SubscriptionMatchedStatus m;
        readers_[i]->get_subscription_matched_status(m);
        if (state_[i] != msg::AGENT_READY || m.current_count < 1)
          missing.push_back(s_.formation.uav(i).id + (seen_[i] ? " (" + to_string(state_[i]) + ")"
                                                               : " (never appeared)"));
      }
      if (missing.empty()) return;
      std::string list;
      for (const auto& m : missing) list += (list.empty() ? "" : ", ") + m;
      if (Clock_t::now() > next_report) {
        std::cout << "waiting for " << missing.size() << " UAV(s): " << list << '\n' << std::flush;
        next_report += std::chrono::seconds(5);
      }
      if (Clock_t::now() > deadline)
        throw Failure("not ready after " + std::to_string(o_.start_timeout.count()) +
                      " s: " + list);
      notifier_.wait_for(std::chrono::milliseconds(50));
    }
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

  /// Takes one record message of UAV i into its queue; false when none was available.
  bool take(topology::UavIndex i) {
    fdds::SampleInfo info;
    if (readers_[i]->take_next_sample(&in_, &info) != ReturnCode_t::RETCODE_OK) return false;
    if (!info.valid_data) return true;
    const std::string& id = s_.formation.uav(i).id;
    codec_.check("UAV " + id, in_.stride(), in_.values(), in_.steps().size());
    for (std::size_t r = 0; r < in_.steps().size(); ++r) {
      const std::int64_t step = in_.steps()[r];
      if (step < next_[i]) continue;
      if (step > next_[i]) {
        if (o_.clock == Clock::kLockstep)
          throw Failure("UAV " + id + " sent step " + std::to_string(step) +
                        ", expected step " + std::to_string(next_[i]));
        // realtime: hold the previous sample over the gap
        while (next_[i] < step && !queues_[i].empty()) hold(i, queues_[i].back());
        next_[i] = step;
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
    const std::int64_t span = in_.through() - through_[i];
    through_[i] = std::max(through_[i], in_.through());
    last_outside_[i] = in_.last_outside();
    if (!credits_.empty() && span > 0) credits_[i].taken(through_[i], static_cast<std::size_t>(span));
    last_progress_ = Clock_t::now();
    return true;
  }

  void follow(sim::TrajectoryWriter& writer, sim::FormationTracker& tracker, sim::RunInfo& info) {
    const auto n = s_.formation.size();
    std::vector<const core::Sample*> samples(n);
    last_progress_ = Clock_t::now();
    const auto interval = live_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(1000);
    auto next_print = Clock_t::now() + interval;
    std::int64_t k = 0;
    while (k <= s_.steps) {
      check_signal();
      poll_status(true);
      // Take only from the UAVs that hold the frontier back: the others stay in DDS, so their
      // writers feel the back-pressure and memory stays bounded.
      bool took = false;
      for (topology::UavIndex i = 0; i < n; ++i)
        if (queues_[i].empty()) took = take(i) || took;
      bool all = true;
      for (const auto& q : queues_) all = all && !q.empty();
      // k runs over the recorded steps only: that is all the monitor receives.
      while (all && k <= s_.steps) {
        for (topology::UavIndex i = 0; i < n; ++i) samples[i] = &queues_[i].front();
        tracker.observe_recorded(k, samples, last_outside_);
        writer.write(k, samples);
        info.last_step = k;
        for (auto& q : queues_) q.pop_front();
        k = next_recorded(k);
        for (const auto& q : queues_) all = all && !q.empty();
      }
      if (Clock_t::now() >= next_print) {
        if (live_)
          draw_live(info.last_step + 1, tracker);
        else
          progress(info.last_step + 1, tracker);
        next_print = Clock_t::now() + interval;
      }
      if (k > s_.steps) break;
      if (!took && !all) {
        // A UAV that is done but whose last samples never came: realtime holds its last sample
        // to the end (and counts it); lockstep cannot lose data, so that is an error.
        for (topology::UavIndex i = 0; i < n; ++i) {
          if (!queues_[i].empty() || state_[i] != msg::AGENT_DONE || take(i)) continue;
          if (o_.clock == Clock::kLockstep || next_[i] == 0)
            throw Failure("UAV " + s_.formation.uav(i).id + " is done but its samples from step " +
                          std::to_string(next_[i]) + " on never arrived");
          hold(i, last_[i]);
          last_progress_ = Clock_t::now();
        }
        if (Clock_t::now() - last_progress_ > o_.stall_timeout) {
          std::string waiting;
          for (topology::UavIndex i = 0; i < n; ++i)
            if (queues_[i].empty()) waiting += (waiting.empty() ? "" : ", ") + s_.formation.uav(i).id;
          throw Failure("no progress for " + std::to_string(o_.stall_timeout.count()) +
                        " s; waiting for step " + std::to_string(k) + " of " + waiting);
        }
        notifier_.wait_for(std::chrono::milliseconds(20));
      }
    }
    info.held_steps = held_;
  }

  /// The live view (stdout is a terminal, no --plain): redrawn in place a few times a second.
  /// One row per UAV, indented by depth, with its leader, error norm against its leader and the
  /// lead, adaptive gain norm and status; a progress bar of sim time. With more UAVs than fit
  /// the terminal, the worst are shown and the rest summarised. NO_COLOR turns colours off.
  void draw_live(std::int64_t k, const sim::FormationTracker& tracker) {
    const bool color = std::getenv("NO_COLOR") == nullptr;
    auto paint = [&](const char* code, const std::string& text) {
      return color ? std::string("\x1b[") + code + "m" + text + "\x1b[0m" : text;
    };
    winsize ws{};
    const int rows = ::ioctl(STDOUT_FILENO, TIOCGWINSZ, &ws) == 0 && ws.ws_row > 8 ? ws.ws_row : 24;
    const double t = static_cast<double>(std::max<std::int64_t>(k - 1, 0)) * s_.dt;
    const int width = 40;
    const int filled = static_cast<int>(width * std::min(1.0, t / s_.duration));
    std::ostringstream o;
    o << "\x1b[H" << s_.name << "  [" << std::string(static_cast<std::size_t>(filled), '#')
      << std::string(static_cast<std::size_t>(width - filled), '.') << "] ";
    char head[128];
    std::snprintf(head, sizeof head, "%7.2f / %.2f s  %s  run %s", t, s_.duration,
                  o_.clock == Clock::kLockstep ? "lockstep" : "realtime", o_.dds.run.c_str());
    o << head << "\x1b[K\n";
    char line[256];
    std::snprintf(line, sizeof line, "%-24s %-10s %12s %12s %10s  %s", "UAV", "leader",
                  "|e| leader", "|e| lead", "|Theta|", "status");
    o << line << "\x1b[K\n";
    struct Row {
      topology::UavIndex i;
      double err;
    };
    std::vector<Row> order;
    for (topology::UavIndex i : s_.formation.topological_order()) {
      const auto& tr = tracker.tracking()[i];
      order.push_back(Row{i, tr.final_error.size() ? tr.final_error_norm : 0.0});
    }
    const std::size_t room = static_cast<std::size_t>(std::max(3, rows - 5));
    std::vector<Row> shown = order;
    if (order.size() > room) {  // keep the worst, in formation order
      std::vector<Row> by_err = order;
      std::stable_sort(by_err.begin(), by_err.end(), [](const Row& a, const Row& b) { return a.err > b.err; });
      by_err.resize(room - 1);
      shown.clear();
      for (const auto& r : order)
        for (const auto& w : by_err)
          if (w.i == r.i) shown.push_back(r);
    }
    std::size_t converged = 0, followers = 0;
    for (const auto& r : order) {
      const auto& u = s_.formation.uav(r.i);
      if (u.leader) {
        ++followers;
        converged += tracker.tracking()[r.i].converged;
      }
    }
    for (const auto& r : shown) {
      const auto& u = s_.formation.uav(r.i);
      const auto& tr = tracker.tracking()[r.i];
      std::string status = to_string(state_[r.i]);
      std::string code = "0";
      if (state_[r.i] == msg::AGENT_RUNNING || state_[r.i] == msg::AGENT_DONE) {
        if (u.leader && tr.final_error.size()) {
          status = tr.converged ? "converged" : "running";
          code = tr.converged ? "32" : "33";
        } else {
          status = state_[r.i] == msg::AGENT_DONE ? "done" : "running";
        }
      }
      if (state_[r.i] == msg::AGENT_FAILED) code = "31";
      double gain = 0;  // newest received: the largest channel's ||Theta||_F
      for (Eigen::Index c = 0; c < last_[r.i].gain_norm.size(); ++c)
        gain = std::max(gain, last_[r.i].gain_norm[c]);
      const std::string name = std::string(2 * u.depth, ' ') + u.id;
      const std::string leader = u.leader ? s_.formation.uav(*u.leader).id : "-";
      char e1[32] = "-", e2[32] = "-", g[32] = "-";
      if (u.leader && tr.final_error.size()) {
        std::snprintf(e1, sizeof e1, "%.3g", tr.final_error_norm);
        std::snprintf(e2, sizeof e2, "%.3g", tr.final_error_to_lead.norm());
        std::snprintf(g, sizeof g, "%.3g", gain);
      }
      std::snprintf(line, sizeof line, "%-24s %-10s %12s %12s %10s  ", name.substr(0, 24).c_str(),
                    leader.c_str(), e1, e2, g);
      o << line << paint(code.c_str(), status) << "\x1b[K\n";
    }
    if (shown.size() < order.size())
      o << "... " << order.size() - shown.size() << " more UAVs not shown (smaller errors)\x1b[K\n";
    o << converged << " of " << followers << " followers within tolerance\x1b[K\n\x1b[J" << std::flush;
    std::cout << o.str() << std::flush;
  }

  void progress(std::int64_t k, const sim::FormationTracker& tracker) {
    double worst = 0;
    std::string who = "-";
    for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
      const auto& t = tracker.tracking()[i];
      if (s_.formation.uav(i).leader && t.final_error.size() && t.final_error_norm >= worst) {
        worst = t.final_error_norm;
        who = s_.formation.uav(i).id;
      }
    }
    std::size_t running = 0;
    for (auto st : state_) running += st == msg::AGENT_RUNNING;
    char line[256];
    std::snprintf(line, sizeof line, "t = %7.2f / %.2f s  %zu/%zu UAVs running  worst error %.3g (%s)",
                  static_cast<double>(std::max<std::int64_t>(k - 1, 0)) * s_.dt, s_.duration,
                  running, s_.formation.size(), worst, who.c_str());
    std::cout << line << '\n' << std::flush;
  }

  AgentOptions o_;
  scenario::Scenario s_;
  SampleCodec codec_;
  std::vector<scenario::UavPlan> plans_;
  std::string dir_;
  Notifier notifier_;
  std::unique_ptr<Dds> dds_;
  fdds::DataWriter* status_w_ = nullptr;
  fdds::DataReader* status_r_ = nullptr;
  fdds::DataWriter* control_w_ = nullptr;
  fdds::DataReader* control_r_ = nullptr;
  std::vector<CreditReporter> credits_;  ///< lockstep: per UAV
  std::vector<fdds::DataReader*> readers_;
  std::vector<std::deque<core::Sample>> queues_;
  std::vector<msg::AgentState> state_;
  std::vector<bool> seen_;
  std::vector<std::int64_t> next_;
  std::vector<core::Sample> last_;  ///< newest sample of each UAV (realtime hold)
  msg::UavRecords in_;
  std::vector<std::int64_t> through_;       ///< per UAV: steps covered by its records so far
  std::vector<std::int64_t> last_outside_;  ///< per follower: its own tracking (UavRecords)
  Clock_t::time_point start_, last_progress_;
  bool live_ = false;  ///< stdout is a terminal and no --plain
  std::int64_t held_ = 0;
};

}  // namespace

int main(int argc, char** argv) {
  AgentOptions o;
  CLI::App app{"wingman-monitor: watch a wingman formation converge, over DDS"};
  add_monitor_options(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  setup_logging("monitor", o.log_level);
  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  try {
    finish_options(o);
    Monitor m(o);
    return m.run();
  } catch (const topology::TopologyError& e) {
    for (const auto& p : e.problems()) std::cerr << "error: " << p.to_string() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
  }
  return 2;
}
