#include "wingman/sim/sim.h"

#include <charconv>
#include <chrono>
#include <cstdio>
#include <memory>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <stdexcept>

#include "wingman/util/process.h"

namespace wingman::sim {
namespace fs = std::filesystem;

FormationTracker::FormationTracker(const scenario::Scenario& s) : s_(s), tracking_(s.formation.size()) {}

bool within_tolerance(const core::VectorXd& e, const core::VectorXd& tolerance) {
  for (Eigen::Index j = 0; j < e.size(); ++j)
    if (!(std::fabs(e[j]) <= tolerance[j])) return false;
  return true;
}

void FormationTracker::observe(std::int64_t k, const std::vector<const core::Sample*>& samples) {
  update(k, samples, nullptr);
}

void FormationTracker::observe_recorded(std::int64_t k, const std::vector<const core::Sample*>& samples,
                                        const std::vector<std::int64_t>& last_outside) {
  update(k, samples, &last_outside);
}

void FormationTracker::update(std::int64_t k, const std::vector<const core::Sample*>& samples,
                              const std::vector<std::int64_t>* last_outside) {
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
    const auto leader = s_.formation.uav(i).leader;
    if (!leader) continue;
    Tracking& tr = tracking_[i];
    tr.final_error = samples[i]->x - samples[*leader]->x;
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
  }
}

bool FormationTracker::all_converged() const {
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i)
    if (s_.formation.uav(i).leader && !tracking_[i].converged) return false;
  return true;
}

TrajectoryWriter::TrajectoryWriter(const scenario::Scenario& s, const std::string& path)
    : s_(s),
      path_(path),
      partial_(path + ".partial"),
      gains_path_((fs::path(path).parent_path() / "gains.csv").string()),
      gains_partial_(gains_path_ + ".partial") {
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
  if (f_) std::fclose(f_);
  if (g_) std::fclose(g_);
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

/// Starts a CSV row with "t,uav".
void begin_row(std::string& row, double t, const std::string& id) {
  row.clear();
  append_number(row, t);
  row += ',';
  row += id;
}

void end_row(std::FILE* f, std::string& row) {
  row += '\n';
  std::fwrite(row.data(), 1, row.size(), f);
}
}  // namespace

void TrajectoryWriter::write(std::int64_t, const std::vector<const core::Sample*>& samples) {
  std::string row;
  for (topology::UavIndex i : s_.formation.topological_order()) {
    const core::Sample& x = *samples[i];
    const std::string& id = s_.formation.uav(i).id;
    begin_row(row, x.t, id);
    append_values(row, x.x);
    append_values(row, x.u);
    end_row(f_, row);
    begin_row(row, x.t, id);
    append_values(row, x.gain_norm);
    end_row(g_, row);
  }
}

void TrajectoryWriter::finish() {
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
  j["status"] = info.error.empty() ? "completed" : "failed";
  if (!info.error.empty()) {
    j["error"] = info.error;
    j["last_step"] = info.last_step;
  }
  if (info.held_steps > 0) j["held_steps"] = info.held_steps;
  bool all = true;
  ordered_json agents = ordered_json::array();
  for (topology::UavIndex i : s.formation.topological_order()) {
    const auto& u = s.formation.uav(i);
    ordered_json a;
    a["id"] = u.id;
    a["leader"] = u.leader ? ordered_json(s.formation.uav(*u.leader).id) : ordered_json(nullptr);
    a["depth"] = u.depth;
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
      all = all && t.converged;
    }
    agents.push_back(a);
  }
  j["converged"] = all && info.error.empty();
  j["agents"] = agents;
  return j.dump(2) + "\n";
}

std::string to_string(const Event& e) {
  const std::string t = "t = " + number(e.t, 0) + " s: ";
  const std::string why = e.cause.empty() ? "" : " (" + e.cause + ")";
  if (e.kind == "lost") return t + e.uav + " lost" + why;
  if (e.kind == "cut") return t + "link " + e.from + " -> " + e.uav + " cut" + why;
  if (e.kind == "restored") return t + "link " + e.from + " -> " + e.uav + " restored" + why;
  if (e.kind == "switch")
    return t + e.uav + " switched from " + (e.from.empty() ? "-" : e.from) + " to " +
           (e.to.empty() ? "none" : e.to) + why;
  return t + e.kind + " " + e.uav + why;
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
  std::size_t followers = 0, ok = 0;
  for (topology::UavIndex i : s.formation.topological_order()) {
    const auto& u = s.formation.uav(i);
    if (!u.leader) continue;
    const auto& t = tracking[i];
    ++followers;
    ok += t.converged;
    os += pad(u.id, 10) + pad(s.formation.uav(*u.leader).id, 10);
    for (std::size_t k = 0; k < s.state_names.size(); ++k)
      os += (t.final_error.size() ? number(t.final_error[static_cast<Eigen::Index>(k)] *
                                        display_unit(s.state_units[k]).second)
                                  : std::string("          -")) +
            " ";
    os += pad(t.converged ? "yes" : "no", 10) +
          (t.converge_time ? number(*t.converge_time, 0) : std::string("-")) + "\n";
  }
  const bool all = ok == followers && info.error.empty();
  os += std::string(all ? "converged: " : "NOT converged: ") + std::to_string(ok) + " of " +
        std::to_string(followers) + " followers within tolerance\n";
  return os;
}

SimResult run_inprocess(const scenario::Scenario& s, const std::vector<scenario::UavPlan>& plans,
                        const std::string& out_dir) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<core::UavSim> uavs;
  uavs.reserve(plans.size());
  for (const auto& p : plans) uavs.emplace_back(p.config);
  std::vector<const core::Sample*> samples(plans.size(), nullptr);
  FormationTracker tracker(s);
  std::unique_ptr<TrajectoryWriter> writer;
  if (!out_dir.empty()) {
    fs::create_directories(out_dir);
    writer = std::make_unique<TrajectoryWriter>(s, (fs::path(out_dir) / "trajectory.csv").string());
  }
  const auto& order = s.formation.topological_order();
  for (std::int64_t k = 0; k <= s.steps; ++k) {
    for (topology::UavIndex i : order) {
      const auto leader = s.formation.uav(i).leader;
      samples[i] = &uavs[i].step(k, leader ? samples[*leader] : nullptr);
    }
    tracker.observe(k, samples);
    if (writer && writer->records(k)) writer->write(k, samples);
  }
  SimResult r;
  r.info.controller = controller_name(plans);
  r.info.mode = "inprocess";
  r.info.steps = s.steps;
  r.info.last_step = s.steps;
  r.tracking = tracker.tracking();
  r.converged = tracker.all_converged();
  for (const auto* x : samples) r.final_samples.push_back(*x);
  r.info.wall_time_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  if (writer) {
    writer->finish();
    util::write_file_atomic((fs::path(out_dir) / "summary.json").string(),
                            summary_json(s, r.info, r.tracking));
  }
  return r;
}

}  // namespace wingman::sim
