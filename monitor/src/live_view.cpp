#include "wingman/monitor/live_view.h"

#include <sys/ioctl.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <sstream>

namespace wingman::monitor {

namespace {
const char* name(LiveUav::State s) {
  switch (s) {
    case LiveUav::State::kStarting: return "starting";
    case LiveUav::State::kReady: return "ready";
    case LiveUav::State::kRunning: return "running";
    case LiveUav::State::kDone: return "done";
    case LiveUav::State::kFailed: return "failed";
    case LiveUav::State::kLost: return "lost";
  }
  return "?";
}
}  // namespace

LiveView::LiveView(const scenario::Scenario& s, bool terminal, std::string mode, std::string run)
    : s_(s), terminal_(terminal), mode_(std::move(mode)), run_(std::move(run)) {}

std::chrono::milliseconds LiveView::interval() const {
  return terminal_ ? std::chrono::milliseconds(250) : std::chrono::milliseconds(1000);
}

void LiveView::begin() const {
  if (terminal_) std::cout << "\x1b[2J";
}

void LiveView::show(std::int64_t k, const std::vector<sim::Tracking>& tracking,
                    const std::vector<LiveUav>& uavs, const std::vector<sim::Event>& events) const {
  if (terminal_)
    draw(k, tracking, uavs, events);
  else
    line(k, tracking, uavs);
}

void LiveView::draw(std::int64_t k, const std::vector<sim::Tracking>& tracking,
                    const std::vector<LiveUav>& uavs, const std::vector<sim::Event>& events) const {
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
  std::snprintf(head, sizeof head, "%7.2f / %.2f s  %s  run %s", t, s_.duration, mode_.c_str(),
                run_.c_str());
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
    const auto& tr = tracking[i];
    order.push_back(Row{i, tr.final_error.size() ? tr.final_error_norm : 0.0});
  }
  const std::size_t shown_events = std::min<std::size_t>(events.size(), 4);
  const std::size_t room =
      static_cast<std::size_t>(std::max(3, rows - 5 - static_cast<int>(shown_events)));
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
    if (s_.formation.uav(r.i).leader && uavs[r.i].state != LiveUav::State::kLost) {
      ++followers;
      converged += tracking[r.i].converged;
    }
  }
  for (const auto& r : shown) {
    const auto& u = s_.formation.uav(r.i);
    const auto& tr = tracking[r.i];
    const LiveUav& lu = uavs[r.i];
    std::string status = name(lu.state);
    std::string code = "0";
    if (lu.state == LiveUav::State::kRunning || lu.state == LiveUav::State::kDone) {
      if (lu.leader && tr.final_error.size()) {
        status = tr.converged ? "converged" : "running";
        code = tr.converged ? "32" : "33";
      } else {
        status = lu.state == LiveUav::State::kDone ? "done" : "running";
      }
    }
    if (lu.state == LiveUav::State::kFailed || lu.state == LiveUav::State::kLost) code = "31";
    const std::string id = std::string(2 * u.depth, ' ') + u.id;
    // A re-parented UAV shows its new leader with an arrow: "-> left1".
    std::string leader = lu.leader ? s_.formation.uav(*lu.leader).id : "-";
    if (lu.leader != u.leader) leader = "-> " + leader;
    char e1[32] = "-", e2[32] = "-", g[32] = "-";
    if (lu.leader && tr.final_error.size()) {
      std::snprintf(e1, sizeof e1, "%.3g", tr.final_error_norm);
      std::snprintf(e2, sizeof e2, "%.3g", tr.final_error_to_lead.norm());
      std::snprintf(g, sizeof g, "%.3g", lu.gain_norm);
    }
    std::snprintf(line, sizeof line, "%-24s %-10s %12s %12s %10s  ", id.substr(0, 24).c_str(),
                  leader.c_str(), e1, e2, g);
    o << line << paint(code.c_str(), status) << "\x1b[K\n";
  }
  if (shown.size() < order.size())
    o << "... " << order.size() - shown.size() << " more UAVs not shown (smaller errors)\x1b[K\n";
  o << converged << " of " << followers << " followers within tolerance\x1b[K\n";
  for (std::size_t e = events.size() - shown_events; e < events.size(); ++e)
    o << paint("36", sim::to_string(events[e])) << "\x1b[K\n";
  o << "\x1b[J";
  std::cout << o.str() << std::flush;
}

void LiveView::line(std::int64_t k, const std::vector<sim::Tracking>& tracking,
                    const std::vector<LiveUav>& uavs) const {
  double worst = 0;
  std::string who = "-";
  for (topology::UavIndex i = 0; i < s_.formation.size(); ++i) {
    const auto& t = tracking[i];
    if (uavs[i].leader && t.final_error.size() && t.final_error_norm >= worst) {
      worst = t.final_error_norm;
      who = s_.formation.uav(i).id;
    }
  }
  std::size_t running = 0;
  for (const auto& u : uavs) running += u.state == LiveUav::State::kRunning;
  char text[256];
  std::snprintf(text, sizeof text, "t = %7.2f / %.2f s  %zu/%zu UAVs running  worst error %.3g (%s)",
                static_cast<double>(std::max<std::int64_t>(k - 1, 0)) * s_.dt, s_.duration, running,
                s_.formation.size(), worst, who.c_str());
  std::cout << text << '\n' << std::flush;
}

}  // namespace wingman::monitor
