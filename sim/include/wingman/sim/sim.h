// wingman/sim/sim.h: running a formation in one process, and the records every run writes.
//
// The in-process simulator steps every UAV through core::UavSim::step in topological order
// (leaders first). The tracker and the writers here are shared with the distributed monitor, so
// that `wingman sim` and `wingman run` produce the same trajectory.csv and summary.json.
#pragma once

#include <cstdint>
#include <cstdio>
#include <optional>
#include <string>
#include <vector>

#include "wingman/core/uav.h"
#include "wingman/reference/reference.h"
#include "wingman/scenario/scenario.h"

namespace wingman::sim {

/// Convergence of one follower against its nominal leader.
struct Tracking {
  core::VectorXd final_error;      ///< follower minus leader at the last step [SI]
  double final_error_norm = 0;     ///< Euclidean norm of final_error
  bool converged = false;          ///< every |error_i| <= tolerance_i at the last step
  std::optional<double> converge_time;  ///< time after which the error stays within [s]
  std::int64_t last_outside = -1;  ///< last step with some |error_i| > tolerance_i
  core::VectorXd final_error_to_lead;  ///< follower minus the lead at the last step [SI]
  bool lost = false;  ///< it left the formation (its values are those of its last step)
};

/// Whether every |e_i| <= tolerance_i (the formation-keeping test of the scenario).
bool within_tolerance(const core::VectorXd& e, const core::VectorXd& tolerance);

/// One follower's tracking against its nominal leader on every step: what an agent computes for
/// itself (it holds its leader's samples) and the in-process simulator computes per follower.
class FollowerTracker {
 public:
  explicit FollowerTracker(core::VectorXd tolerance) : tolerance_(std::move(tolerance)) {}
  /// Step k: the follower's state x_k and its leader's xm_k [SI].
  void observe(std::int64_t k, const core::VectorXd& x, const core::VectorXd& xm) {
    if (!within_tolerance(x - xm, tolerance_)) last_outside_ = k;
  }
  /// The last step observed with some |x_i - xm_i| > tolerance_i; -1 when none.
  std::int64_t last_outside() const { return last_outside_; }

 private:
  core::VectorXd tolerance_;
  std::int64_t last_outside_ = -1;
};

/// Feeds on every UAV's sample of each step, leaders' and followers' alike.
class FormationTracker {
 public:
  explicit FormationTracker(const scenario::Scenario& s);
  /// All samples of step k, indexed like the formation's UAVs.
  void observe(std::int64_t k, const std::vector<const core::Sample*>& samples);
  /// The distributed monitor's form: the samples of a recorded step k, and per UAV the
  /// FollowerTracker::last_outside() its agent computed over every step up to at least k.
  /// After the last step, the result equals observe() fed every step.
  void observe_recorded(std::int64_t k, const std::vector<const core::Sample*>& samples,
                        const std::vector<std::int64_t>& last_outside);
  /// The general form, for formations whose links change: per UAV its sample of step k
  /// (nullptr: it has left the formation, its tracking keeps its last values and it is marked
  /// lost) and per follower the sample it is tracked against: its current leader's of step k,
  /// or, when that leader has left, the leader's last recorded one. `last_outside` as in
  /// observe_recorded, or null to compute it here.
  void observe_against(std::int64_t k, const std::vector<const core::Sample*>& samples,
                       const std::vector<const core::Sample*>& refs,
                       const std::vector<std::int64_t>* last_outside);
  const std::vector<Tracking>& tracking() const { return tracking_; }
  /// Every follower still in the formation is within tolerance.
  bool all_converged() const;

 private:
  const scenario::Scenario& s_;
  std::vector<Tracking> tracking_;
  std::vector<Tracking> recorded_;  ///< as of each UAV's last recorded step
};

/// trajectory.csv: header `t,uav,<states...>,<inputs...>`, one row per UAV per recorded step
/// (every record_every-th and always the last), UAVs in topological order, numbers in the
/// shortest form that reads back to the same double (std::to_chars).
/// Beside it, gains.csv: `t,uav,<channel>_gain_norm...` (||Theta||_F of each channel's adaptive
/// law; 0 for the lead and the fixed law) on the same rows. Both are written to NAME.partial and
/// renamed by finish(): a crashed run leaves the partial files, never a truncated file under
/// the final name.
class TrajectoryWriter {
 public:
  TrajectoryWriter(const scenario::Scenario& s, const std::string& path);
  /// The records a monitor that died left (wingman-monitor --take-over): continues NAME.partial
  /// and gains.csv.partial, first cut back to whole lines and to the last step whose rows are
  /// all there (a step with fewer rows than the one before it was cut short). Without them (or
  /// with only a header), starts afresh. Throws std::runtime_error when they cannot be written.
  struct Continue {};
  TrajectoryWriter(const scenario::Scenario& s, const std::string& path, Continue);
  /// Continue: the last step whose rows were kept (-1: none), and the gaps already marked in
  /// them (write_gap): [first missing step, first step after the gap) each.
  std::int64_t continued_through() const { return continued_through_; }
  const std::vector<std::pair<std::int64_t, std::int64_t>>& earlier_gaps() const { return gaps_; }
  ~TrajectoryWriter();
  TrajectoryWriter(const TrajectoryWriter&) = delete;
  TrajectoryWriter& operator=(const TrajectoryWriter&) = delete;
  bool records(std::int64_t k) const;
  /// Rows of step k for every UAV (samples indexed like the formation's UAVs).
  void write(std::int64_t k, const std::vector<const core::Sample*>& samples);
  /// Marks records missing from step k on (up to the next row written): a row of `nan` values
  /// at t = k dt for every UAV with `present[i]`, in both files. Every reader of the files takes
  /// them as missing values (pandas NaN; a plotted line breaks there), the column count stays.
  void write_gap(std::int64_t k, const std::vector<bool>& present);
  /// Writes the rows collected so far to the .partial files (a monitor that dies loses only the
  /// rows since its last flush).
  void flush();
  void finish();

 private:
  void begin_files();  ///< both .partial files afresh, with their headers
  const scenario::Scenario& s_;
  std::string path_, partial_, gains_path_, gains_partial_;
  std::FILE* f_ = nullptr;
  std::FILE* g_ = nullptr;
  std::string rows_, gain_rows_;  ///< rows not written yet (flushed a MiB at a time)
  double t_ = 0;                  ///< the t of the last row, and its text
  std::string t_text_;
  std::int64_t continued_through_ = -1;
  std::vector<std::pair<std::int64_t, std::int64_t>> gaps_;
};

/// The records' events are the reference rule's (wingman/reference/event.h).
using reference::Event;
using reference::to_string;

struct RunInfo {
  std::string controller;  ///< "mrac", "fixed" or "mixed"
  std::string mode;        ///< "inprocess", "lockstep", "realtime"
  std::int64_t steps = 0;
  double wall_time_s = 0;
  std::string error;            ///< non-empty: the run failed (summary "status": "failed")
  std::int64_t last_step = -1;  ///< last step every UAV completed (-1: none); = steps when done
  std::int64_t held_steps = 0;  ///< realtime: steps the monitor filled by holding a sample
  std::vector<Event> events;     ///< in reference::sort_events order
  /// Per UAV (formation index): the leader it ended on (empty: the lead). Empty vector: every
  /// follower ended on its nominal leader.
  std::vector<std::string> final_leader;
  /// Per UAV: the step from which it was lost (-1: it flew to the end). Empty: none lost.
  std::vector<std::int64_t> lost_at;
  /// Per UAV: steps it flew with no reference (stale data or none yet). Empty: none.
  std::vector<std::int64_t> no_reference_steps;
  std::size_t unplanned_losses = 0;  ///< UAVs lost without a plan (killed), absorbed by failover
  /// Recorded steps missing from the records, [first, end) each: the run's monitor died and a
  /// replacement wrote the records from the step it joined on. Each is an event in summary.json
  /// ("records_gap"), which then says "records_complete": false.
  std::vector<std::pair<std::int64_t, std::int64_t>> record_gaps;
  /// An attached monitor's records (wingman-monitor --attach RUN --out DIR): the first step
  /// they hold (summary.json "records_from_step"); 0: from the start.
  std::int64_t records_from = 0;
  /// An attached monitor left before the end (summary.json "status": "detached")
  bool detached = false;
};

/// Puts a run's link outcome (reference::outcome, or the monitor's reference::ReportedLinks)
/// into `info`: its events, final leaders, losses and no-reference counts.
void fill_links(const reference::Outcome& links, RunInfo& info);

/// The paper's display unit for an SI unit and the factor from SI (rad -> deg, rad/s -> deg/s;
/// others unchanged).
std::pair<std::string, double> display_unit(const std::string& si);
/// `v` as "%*.4g" in `width` columns.
std::string number(double v, int width = 11);
/// `s` padded with spaces to `width` columns (at least one space after it).
std::string pad(const std::string& s, std::size_t width);

/// The table printed at the end of a run (sim and monitor alike): per follower its leader, the
/// final error of every state in display units (m/s, deg, deg/s), converged and when. Not the
/// events: the monitor prints each as it comes, `wingman sim` after the table (event_lines).
std::string final_table(const scenario::Scenario& s, const RunInfo& info,
                        const std::vector<Tracking>& tracking);
/// "event: <to_string(e)>\n" for each of the run's events.
std::string event_lines(const RunInfo& info);

/// summary.json (SI units), see docs/scenarios.md#records.
std::string summary_json(const scenario::Scenario& s, const RunInfo& info,
                         const std::vector<Tracking>& tracking);

struct SimResult {
  RunInfo info;
  std::vector<Tracking> tracking;
  bool converged = false;
  std::vector<core::Sample> final_samples;  ///< per UAV, step `steps`
};

/// Runs the whole formation in this process. With `out_dir` non-empty, writes
/// out_dir/trajectory.csv and out_dir/summary.json (creating out_dir).
SimResult run_inprocess(const scenario::Scenario& s, const std::vector<scenario::UavPlan>& plans,
                        const std::string& out_dir);

/// "mrac", "fixed", or "mixed" over the followers of a plan.
std::string controller_name(const std::vector<scenario::UavPlan>& plans);

}  // namespace wingman::sim
