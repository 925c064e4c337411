#include "wingman/sim/sim.h"

#include <charconv>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <memory>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "wingman/core/ring_queue.h"
#include "wingman/reference/links.h"
#include "wingman/reference/reference.h"
#include "wingman/util/process.h"

namespace wingman::sim {
namespace fs = std::filesystem;

FormationTracker::FormationTracker(const scenario::Scenario& s)
    : s_(s), tracking_(s.formation.size()), recorded_(s.formation.size()) {}

bool within_tolerance(const core::VectorXd& e, const core::VectorXd& tolerance) {
  for (Eigen::Index j = 0; j < e.size(); ++j)
    if (!(std::fabs(e[j]) <= tolerance[j])) return false;
  return true;
}

void FormationTracker::observe(std::int64_t k, const std::vector<const core::Sample*>& samples) {
  std::vector<const core::Sample*> refs(samples.size(), nullptr);
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i)
    if (const auto l = s_.formation.uav(i).leader) refs[i] = samples[*l];
  observe_against(k, samples, refs, nullptr);
}

void FormationTracker::observe_recorded(std::int64_t k, const std::vector<const core::Sample*>& samples,
                                        const std::vector<std::int64_t>& last_outside) {
  std::vector<const core::Sample*> refs(samples.size(), nullptr);
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i)
    if (const auto l = s_.formation.uav(i).leader) refs[i] = samples[*l];
  observe_against(k, samples, refs, &last_outside);
}

void FormationTracker::observe_against(std::int64_t k, const std::vector<const core::Sample*>& samples,
                                       const std::vector<const core::Sample*>& refs,
                                       const std::vector<std::int64_t>* last_outside) {
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
    if (!s_.formation.uav(i).leader) continue;
    Tracking& tr = tracking_[i];
    if (!samples[i]) {
      // It has left: its values are those of its last recorded step (all the monitor sees of
      // it), with the tracking its agent computed over every step it flew.
      if (tr.lost) continue;
      const std::int64_t lo = last_outside ? (*last_outside)[i] : tr.last_outside;
      tr = recorded_[i];
      tr.last_outside = lo;
      tr.converge_time.reset();
      if (tr.converged) tr.converge_time = static_cast<double>(tr.last_outside + 1) * s_.dt;
      tr.lost = true;
      continue;
    }
    tr.final_error = samples[i]->x - refs[i]->x;
    tr.final_error_to_lead = samples[i]->x - samples[s_.formation.lead()]->x;
    const bool within = within_tolerance(tr.final_error, s_.tolerance);
    if (last_outside)
      tr.last_outside = (*last_outside)[i];
    else if (!within)
      tr.last_outside = k;
    tr.final_error_norm = tr.final_error.norm();
    tr.converged = within;
    tr.converge_time.reset();
    if (within) tr.converge_time = static_cast<double>(tr.last_outside + 1) * s_.dt;
    if (s_.recorded(k)) recorded_[i] = tr;
  }
}

bool FormationTracker::all_converged() const {
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i)
    if (s_.formation.uav(i).leader && !tracking_[i].lost && !tracking_[i].converged) return false;
  return true;
}

namespace {
constexpr std::size_t kFileBuffer = std::size_t{1} << 20;  // [bytes]
}  // namespace

TrajectoryWriter::TrajectoryWriter(const scenario::Scenario& s, const std::string& path)
    : s_(s),
      path_(path),
      partial_(path + ".partial"),
      gains_path_((fs::path(path).parent_path() / "gains.csv").string()),
      gains_partial_(gains_path_ + ".partial") {
  begin_files();
}

void TrajectoryWriter::begin_files() {
  const scenario::Scenario& s = s_;
  f_ = std::fopen(partial_.c_str(), "w");
  if (!f_) throw std::runtime_error("cannot write '" + partial_ + "'");
  g_ = std::fopen(gains_partial_.c_str(), "w");
  if (!g_) throw std::runtime_error("cannot write '" + gains_partial_ + "'");
  std::string h = "t,uav";
  for (const auto& n : s.state_names) h += "," + n;
  for (const auto& n : s.input_names) h += "," + n;
  std::fprintf(f_, "%s\n", h.c_str());
  std::string g = "t,uav";
  for (const auto& c : s.channel_names) g += "," + c + "_gain_norm";
  std::fprintf(g_, "%s\n", g.c_str());
}

TrajectoryWriter::~TrajectoryWriter() {  // not finished: the .partial files stay for inspection
  if (f_) {
    std::fwrite(rows_.data(), 1, rows_.size(), f_);
    std::fclose(f_);
  }
  if (g_) {
    std::fwrite(gain_rows_.data(), 1, gain_rows_.size(), g_);
    std::fclose(g_);
  }
}

bool TrajectoryWriter::records(std::int64_t k) const { return s_.recorded(k); }

namespace {
/// Appends `v` in the shortest form that reads back to the same double (std::to_chars): exact,
/// and about ten times cheaper than printf("%.17g").
void append_number(std::string& line, double v) {
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  line.append(buf, r.ptr);
}


/// Appends ",v0,v1,..." for every entry of `v`.
template <class Vector>
void append_values(std::string& row, const Vector& v) {
  for (Eigen::Index j = 0; j < v.size(); ++j) {
    row += ',';
    append_number(row, v[j]);
  }
}

/// Appends "t,uav", the start of a CSV row; `t_text` is t already formatted.
void begin_row(std::string& row, const std::string& t_text, const std::string& id) {
  row += t_text;
  row += ',';
  row += id;
}

}  // namespace

void TrajectoryWriter::write(std::int64_t, const std::vector<const core::Sample*>& samples) {
  // Rows are collected and written a MiB at a time: a big formation's trajectory is hundreds
  // of MB, and a locked fwrite per row through stdio's 4 KiB buffer would be tens of thousands of
  // write calls (docs/performance.md#sample-queues).
  for (topology::UavIndex i : s_.formation.topological_order()) {
    if (!samples[i]) continue;  // it has left the formation
    const core::Sample& x = *samples[i];
    const std::string& id = s_.formation.uav(i).id;
    // Every UAV's row of a step has the same t: formatted once (compared bit for bit, so a
    // sample with another t still gets its own).
    if (t_text_.empty() || std::memcmp(&x.t, &t_, sizeof t_) != 0) {
      t_ = x.t;
      t_text_.clear();
      append_number(t_text_, t_);
    }
    begin_row(rows_, t_text_, id);
    append_values(rows_, x.x);
    append_values(rows_, x.u);
    rows_ += '\n';
    begin_row(gain_rows_, t_text_, id);
    append_values(gain_rows_, x.gain_norm);
    gain_rows_ += '\n';
  }
  for (auto [rows, f] : {std::pair{&rows_, f_}, std::pair{&gain_rows_, g_}})
    if (rows->size() >= kFileBuffer) {
      std::fwrite(rows->data(), 1, rows->size(), f);
      rows->clear();
    }
}

void TrajectoryWriter::write_gap(std::int64_t k, const std::vector<bool>& present) {
  const double t = static_cast<double>(k) * s_.dt;
  std::string t_text;
  append_number(t_text, t);
  for (topology::UavIndex i : s_.formation.topological_order()) {
    if (!present[i]) continue;
    begin_row(rows_, t_text, s_.formation.uav(i).id);
    for (std::size_t j = 0; j < s_.state_names.size() + s_.input_names.size(); ++j) rows_ += ",nan";
    rows_ += '\n';
    begin_row(gain_rows_, t_text, s_.formation.uav(i).id);
    for (std::size_t j = 0; j < s_.channel_names.size(); ++j) gain_rows_ += ",nan";
    gain_rows_ += '\n';
  }
}

void TrajectoryWriter::flush() {
  for (auto [rows, f] : {std::pair{&rows_, f_}, std::pair{&gain_rows_, g_}}) {
    std::fwrite(rows->data(), 1, rows->size(), f);
    std::fflush(f);
    rows->clear();
  }
}

void TrajectoryWriter::finish() {
  std::fwrite(rows_.data(), 1, rows_.size(), f_);
  std::fwrite(gain_rows_.data(), 1, gain_rows_.size(), g_);
  rows_.clear();
  gain_rows_.clear();
  const bool ok = std::fflush(f_) == 0 && std::ferror(f_) == 0;
  const bool gok = std::fflush(g_) == 0 && std::ferror(g_) == 0;
  std::fclose(f_);
  std::fclose(g_);
  f_ = g_ = nullptr;
  if (!ok || std::rename(partial_.c_str(), path_.c_str()) != 0)
    throw std::runtime_error("cannot write '" + path_ + "'");
  if (!gok || std::rename(gains_partial_.c_str(), gains_path_.c_str()) != 0)
    throw std::runtime_error("cannot write '" + gains_path_ + "'");
}

std::string summary_json(const scenario::Scenario& s, const RunInfo& info,
                         const std::vector<Tracking>& tracking) {
  using nlohmann::ordered_json;
  ordered_json j;
  j["scenario"] = s.name;
  j["scenario_file"] = fs::absolute(s.path).lexically_normal().string();
  j["topology"] = s.topology_path;
  j["controller"] = info.controller;
  j["mode"] = info.mode;
  j["dt"] = s.dt;
  j["duration"] = s.duration;
  j["steps"] = info.steps;
  j["wall_time_s"] = info.wall_time_s;
  j["status"] = !info.error.empty() ? "failed" : info.detached ? "detached" : "completed";
  if (!info.error.empty()) {
    j["error"] = info.error;
    j["last_step"] = info.last_step;
  }
  if (info.held_steps > 0) j["held_steps"] = info.held_steps;
  ordered_json events = ordered_json::array();
  for (const auto& e : info.events) {
    ordered_json je;
    je["t"] = e.t;
    je["step"] = e.step;
    je["kind"] = e.kind;
    je["uav"] = e.uav;
    je["from"] = e.from.empty() ? ordered_json(nullptr) : ordered_json(e.from);
    je["to"] = e.to.empty() ? ordered_json(nullptr) : ordered_json(e.to);
    je["cause"] = e.cause;
    events.push_back(je);
  }
  for (const auto& [first, end] : info.record_gaps) {  // among the events, by step
    ordered_json je;
    je["t"] = static_cast<double>(first) * s.dt;
    je["step"] = first;
    je["kind"] = "records_gap";
    je["uav"] = "monitor";
    je["from"] = nullptr;
    je["to"] = nullptr;
    je["cause"] = "no records of steps " + std::to_string(first) + " to " + std::to_string(end - 1) +
                  ": the run's monitor died; a replacement wrote them from step " + std::to_string(end) + " on";
    auto at = events.begin();
    while (at != events.end() && (*at)["step"].get<std::int64_t>() <= first) ++at;
    events.insert(at, je);
  }
  j["events"] = events;
  if (!info.record_gaps.empty()) j["records_complete"] = false;
  if (info.records_from > 0) j["records_from_step"] = info.records_from;
  if (info.unplanned_losses > 0) j["unplanned_losses"] = info.unplanned_losses;
  bool all = true;
  ordered_json agents = ordered_json::array();
  for (topology::UavIndex i : s.formation.topological_order()) {
    const auto& u = s.formation.uav(i);
    ordered_json a;
    a["id"] = u.id;
    a["leader"] = u.leader ? ordered_json(s.formation.uav(*u.leader).id) : ordered_json(nullptr);
    a["depth"] = u.depth;
    if (u.leader)
      a["final_leader"] = info.final_leader.empty() ? s.formation.uav(*u.leader).id
                                                    : info.final_leader[i];
    else
      a["final_leader"] = nullptr;
    const bool lost = !info.lost_at.empty() && info.lost_at[i] >= 0;
    a["lost"] = lost;
    if (lost) a["lost_at"] = static_cast<double>(info.lost_at[i]) * s.dt;
    if (!info.no_reference_steps.empty() && info.no_reference_steps[i] > 0)
      a["no_reference_steps"] = info.no_reference_steps[i];
    if (!u.leader) {
      a["final_error"] = nullptr;
      a["final_error_norm"] = nullptr;
      a["final_error_to_lead_norm"] = nullptr;
      a["converged"] = nullptr;
      a["converge_time"] = nullptr;
    } else {
      const Tracking& t = tracking[i];
      ordered_json e = ordered_json::object();
      for (std::size_t k = 0; k < s.state_names.size(); ++k)
        e[s.state_names[k]] = t.final_error.size() ? t.final_error[static_cast<Eigen::Index>(k)] : 0.0;
      a["final_error"] = e;
      a["final_error_norm"] = t.final_error_norm;
      a["final_error_to_lead_norm"] =
          t.final_error_to_lead.size() ? t.final_error_to_lead.norm() : 0.0;
      a["converged"] = t.converged;
      a["converge_time"] = t.converge_time ? ordered_json(*t.converge_time) : ordered_json(nullptr);
      all = all && (t.converged || lost);
    }
    agents.push_back(a);
  }
  j["converged"] = all && info.error.empty();
  j["agents"] = agents;
  return j.dump(2) + "\n";
}

std::string controller_name(const std::vector<scenario::UavPlan>& plans) {
  std::string name;
  for (const auto& p : plans) {
    if (p.channels.empty()) continue;
    const std::string k = scenario::to_string(p.config.channels.front().kind);
    if (name.empty()) name = k;
    if (name != k) return "mixed";
  }
  return name.empty() ? "none" : name;
}

std::pair<std::string, double> display_unit(const std::string& si) {
  if (si == "rad") return {"deg", 180.0 / M_PI};
  if (si == "rad/s") return {"deg/s", 180.0 / M_PI};
  return {si, 1.0};
}

std::string number(double v, int width) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%*.4g", width, v);
  return buf;
}

std::string pad(const std::string& x, std::size_t w) {
  return x.size() >= w ? x + " " : x + std::string(w - x.size(), ' ');
}

std::string final_table(const scenario::Scenario& s, const RunInfo& info,
                        const std::vector<Tracking>& tracking) {
  std::string os = s.name + " (" + info.controller + ", " + info.mode + "): " +
                   std::to_string(s.steps) + " steps of " + number(s.dt * 1e3, 0) + " ms, " +
                   number(s.duration, 0) + " s simulated in " + number(info.wall_time_s, 0) +
                   " s wall\n";
  os += "final tracking error (follower minus its leader):\n" + pad("UAV", 10) + pad("leader", 10);
  for (std::size_t k = 0; k < s.state_names.size(); ++k)
    os += pad(s.state_names[k] + " [" + display_unit(s.state_units[k]).first + "]", 12);
  os += pad("converged", 10) + "after [s]\n";
  std::size_t followers = 0, ok = 0, lost = 0;
  for (topology::UavIndex i : s.formation.topological_order()) {
    const auto& u = s.formation.uav(i);
    if (!u.leader) continue;
    const auto& t = tracking[i];
    const bool gone = !info.lost_at.empty() && info.lost_at[i] >= 0;
    lost += gone;
    followers += !gone;
    ok += !gone && t.converged;
    const std::string leader =
        info.final_leader.empty() ? s.formation.uav(*u.leader).id : info.final_leader[i];
    os += pad(u.id, 10) + pad(leader, 10);
    for (std::size_t k = 0; k < s.state_names.size(); ++k)
      os += (t.final_error.size() ? number(t.final_error[static_cast<Eigen::Index>(k)] *
                                        display_unit(s.state_units[k]).second)
                                  : std::string("          -")) +
            " ";
    os += pad(gone ? "lost" : t.converged ? "yes" : "no", 10) +
          (gone ? "at " + number(static_cast<double>(info.lost_at[i]) * s.dt, 0)
                : t.converge_time ? number(*t.converge_time, 0) : std::string("-")) +
          "\n";
  }
  const bool all = ok == followers && info.error.empty();
  os += std::string(all ? "converged: " : "NOT converged: ") + std::to_string(ok) + " of " +
        std::to_string(followers) + " followers within tolerance" +
        (lost ? " (" + std::to_string(lost) + " lost)" : "") + "\n";
  return os;
}

std::string event_lines(const RunInfo& info) {
  std::string os;
  for (const auto& e : info.events) os += "event: " + to_string(e) + "\n";
  return os;
}

namespace {
using reference::LinkModel;

/// Leaders before followers for the current leaders (a topological order of the tree the links
/// form now; the model never lets them make a cycle). Lost UAVs keep their place.
std::vector<topology::UavIndex> current_order(const scenario::Scenario& s, const LinkModel& m) {
  const auto n = s.formation.size();
  std::vector<std::vector<topology::UavIndex>> kids(n);
  for (topology::UavIndex i : s.formation.topological_order())
    if (const auto l = m.leader(i)) kids[*l].push_back(i);
  std::vector<topology::UavIndex> order{s.formation.lead()};
  for (std::size_t r = 0; r < order.size(); ++r)
    for (auto c : kids[order[r]]) order.push_back(c);
  return order;
}

/// The in-process samples, as a reference::SampleSource: each UAV's sample of the step in
/// progress (as it steps: `current`), its samples of the last `depth` steps (with faults) and
/// its last recorded one. Pointers stay valid through the step.
class InProcessSamples final : public reference::SampleSource {
 public:
  InProcessSamples(const std::vector<const core::Sample*>& current, std::size_t uavs,
                   std::size_t depth)
      : current_(current), depth_(depth), recent_(depth > 0 ? uavs : 0), last_recorded_(uavs) {}
  void begin(std::int64_t k) { k_ = k; }
  /// After every UAV stepped: keeps this step's samples (and the recorded ones).
  void end(bool recorded) {
    for (topology::UavIndex i = 0; i < current_.size(); ++i) {
      if (!current_[i]) continue;  // it has left the formation
      if (recorded) last_recorded_[i] = *current_[i];
      if (recent_.empty()) continue;
      auto& r = recent_[i];
      if (r.size() == depth_) r.pop_front();
      r.push_back(*current_[i]);
    }
  }
  const core::Sample* at(topology::UavIndex c, std::int64_t j) const override {
    if (j == k_) return current_[c];
    if (recent_.empty() || recent_[c].empty()) return nullptr;
    const auto& r = recent_[c];  // consecutive steps up to the last one c flew
    const std::int64_t front = r.front().step;
    if (j < front || j > r.back().step) return nullptr;
    return &r[static_cast<std::size_t>(j - front)];
  }
  const core::Sample* newest(topology::UavIndex c) const override {
    if (current_[c]) return current_[c];
    return recent_.empty() || recent_[c].empty() ? &last_recorded_[c] : &recent_[c].back();
  }
  const core::Sample* last_recorded(topology::UavIndex c) const override {
    return &last_recorded_[c];
  }

 private:
  const std::vector<const core::Sample*>& current_;
  std::size_t depth_;
  std::int64_t k_ = -1;
  std::vector<core::RingQueue<core::Sample>> recent_;
  std::vector<core::Sample> last_recorded_;
};

}  // namespace

SimResult run_inprocess(const scenario::Scenario& s, const std::vector<scenario::UavPlan>& plans,
                        const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  const auto n = plans.size();
  std::vector<core::UavSim> uavs;
  uavs.reserve(n);
  for (const auto& p : plans) uavs.emplace_back(p.config);
  std::vector<const core::Sample*> samples(n, nullptr), refs(n, nullptr);
  FormationTracker tracker(s);
  std::unique_ptr<TrajectoryWriter> writer;
  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    writer = std::make_unique<TrajectoryWriter>(s, (fs::path(out_dir) / "trajectory.csv").string());
  }
  LinkModel model(s);
  std::vector<Event> events;
  // Without faults every follower flies on its leader's sample of the same step: nothing older
  // is kept.
  InProcessSamples source(samples, n, model.active() ? static_cast<std::size_t>(model.depth()) : 0);
  std::vector<std::optional<reference::FollowerReference>> follower(n);
  for (topology::UavIndex i = 0; i < n; ++i)
    if (s.formation.uav(i).leader) follower[i].emplace(model, i, plans[i].config);
  std::vector<topology::UavIndex> order = s.formation.topological_order();
  for (std::int64_t k = 0; k <= s.steps; ++k) {
    model.advance(k);
    source.begin(k);
    const auto ev = model.take_events();
    events.insert(events.end(), ev.begin(), ev.end());
    if (!ev.empty()) order = current_order(s, model);
    for (topology::UavIndex i : order) {
      if (model.lost(i)) {
        samples[i] = nullptr;
        continue;
      }
      if (!follower[i]) {
        samples[i] = &uavs[i].step(k, nullptr);
        continue;
      }
      if (const auto plan = follower[i]->reparent()) uavs[i].reparent(*plan);
      const auto in = follower[i]->input(k, source, uavs[i]);
      refs[i] = in.track;
      samples[i] = &uavs[i].step(k, in.law, in.adapt);
    }
    tracker.observe_against(k, samples, refs, nullptr);
    if (s.recorded(k) && writer) writer->write(k, samples);
    source.end(s.recorded(k));
  }
  SimResult r;
  r.info.controller = controller_name(plans);
  r.info.mode = "inprocess";
  r.info.steps = s.steps;
  r.info.last_step = s.steps;
  fill_links(reference::outcome(s, model, events), r.info);
  r.tracking = tracker.tracking();
  r.converged = tracker.all_converged();
  for (topology::UavIndex i = 0; i < n; ++i)
    r.final_samples.push_back(samples[i] ? *samples[i] : *source.last_recorded(i));
  r.info.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (writer) {
    writer->finish();
    util::write_file_atomic((fs::path(out_dir) / "summary.json").string(),
                            summary_json(s, r.info, r.tracking));
  }
  return r;
}

void fill_links(const reference::Outcome& links, RunInfo& info) {
  info.events = links.events;
  info.final_leader = links.final_leader;
  info.lost_at = links.lost_at;
  info.no_reference_steps = links.no_reference_steps;
}

}  // namespace wingman::sim
