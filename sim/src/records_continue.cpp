// TrajectoryWriter's Continue: the records a monitor that died left, taken over by its
// replacement (wingman-monitor --take-over, docs/distributed.md#a-monitor-that-dies).
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "wingman/sim/sim.h"

namespace wingman::sim {
namespace fs = std::filesystem;

namespace {

std::string slurp(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// The offset just past each whole line of `text` (a last line without its '\n' is cut short).
std::vector<std::size_t> line_ends(const std::string& text) {
  std::vector<std::size_t> ends;
  for (std::size_t at = text.find('\n'); at != std::string::npos; at = text.find('\n', at + 1))
    ends.push_back(at + 1);
  return ends;
}

/// One recorded step's rows: its step, how many rows, whether they mark a gap (write_gap).
struct StepRows {
  std::int64_t step = 0;
  std::size_t rows = 0;
  bool gap = false;
};

}  // namespace

TrajectoryWriter::TrajectoryWriter(const scenario::Scenario& s, const std::string& path, Continue)
    : s_(s),
      path_(path),
      partial_(path + ".partial"),
      gains_path_((fs::path(path).parent_path() / "gains.csv").string()),
      gains_partial_(gains_path_ + ".partial") {
  const std::string traj = slurp(partial_), gains = slurp(gains_partial_);
  const std::vector<std::size_t> te = line_ends(traj), ge = line_ends(gains);
  // The two files have the same rows, line for line (write, write_gap); whole lines of both.
  const std::size_t lines = std::min(te.size(), ge.size());
  std::vector<StepRows> steps;
  for (std::size_t l = 1; l < lines; ++l) {
    const std::size_t begin = te[l - 1];
    const std::string row = traj.substr(begin, te[l] - begin);
    const auto comma = row.find(',');
    const auto second = comma == std::string::npos ? std::string::npos : row.find(',', comma + 1);
    if (second == std::string::npos) break;  // not a row of ours: keep what comes before it
    const auto step = static_cast<std::int64_t>(std::llround(std::strtod(row.c_str(), nullptr) / s.dt));
    if (steps.empty() || steps.back().step != step) steps.push_back({step, 0, row.compare(second + 1, 3, "nan") == 0});
    ++steps.back().rows;
  }
  // The last step may have been cut short by the monitor's death: fewer rows than the step
  // before it (or, alone, than the formation has UAVs). A gap row at the end has no step after
  // it yet: the replacement marks the whole gap again.
  const auto short_last = [&] {
    const std::size_t before = steps.size() > 1 ? steps[steps.size() - 2].rows : s.formation.size();
    return steps.back().rows < before;
  };
  if (!steps.empty() && short_last()) steps.pop_back();
  while (!steps.empty() && steps.back().gap) steps.pop_back();
  if (steps.empty()) {
    begin_files();
    return;
  }
  std::size_t kept = 0;
  for (std::size_t i = 0; i < steps.size(); ++i) {
    kept += steps[i].rows;
    if (steps[i].gap) gaps_.emplace_back(steps[i].step, steps[i + 1].step);
  }
  continued_through_ = steps.back().step;
  std::error_code ec;
  fs::resize_file(partial_, te[kept], ec);
  if (!ec) fs::resize_file(gains_partial_, ge[kept], ec);
  if (ec) throw std::runtime_error("cannot continue '" + partial_ + "': " + ec.message());
  f_ = std::fopen(partial_.c_str(), "a");
  if (!f_) throw std::runtime_error("cannot write '" + partial_ + "'");
  g_ = std::fopen(gains_partial_.c_str(), "a");
  if (!g_) throw std::runtime_error("cannot write '" + gains_partial_ + "'");
}

}  // namespace wingman::sim
