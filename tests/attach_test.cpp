// A monitor that can come and go (issue 28 item 4): wingman-monitor --attach RUN joins a running
// formation read-only and leaves without effect on it; in realtime `wingman run` replaces a
// monitor that dies, and the records mark the gap; in lockstep a dead monitor ends the run.
// Real processes over real DDS on domains 83 (realtime) and 84 (lockstep); every wait is
// bounded, every child reaped.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "test_support.h"
#include "wingman/scenario/scenario.h"
#include "wingman/sim/sim.h"
#include "wingman/util/process.h"

namespace fs = std::filesystem;
using wingman::testing::processes_with;
using wingman::testing::first_difference;
using wingman::testing::fresh_dir;
using wingman::testing::read;
using wingman::testing::remove_if_passed;
using wingman::testing::scenario_text;
using wingman::testing::write_text;
using wingman::testing::wait_for_text;
using wingman::testing::wait_or_kill;

namespace {

const fs::path kSource = WINGMAN_SOURCE_DIR;
const std::string kWingman = WINGMAN_BIN;
const std::string kMonitor = (fs::path(WINGMAN_BIN).parent_path() / "wingman-monitor").string();

std::string run_id(const std::string& name) { return "t-" + name + "-" + std::to_string(::getpid()); }

fs::path temp_dir(const std::string& name) {
  return fresh_dir(fs::temp_directory_path() / ("wingman_attach_" + name + "_" + std::to_string(::getpid())));
}

/// Pids of the monitors of run RUN (its wingman-monitor processes, attached ones included).
std::vector<int> monitors_of(const std::string& run) {
  std::vector<int> pids = processes_with({"--run", run});
  pids.erase(std::remove_if(pids.begin(), pids.end(),
                            [](int pid) {
                              return read("/proc/" + std::to_string(pid) + "/cmdline").find("wingman-monitor") ==
                                     std::string::npos;
                            }),
             pids.end());
  return pids;
}

/// scenarios/tree15.yaml lasting `duration`, recording every `record`, written to dir.
fs::path tree15(const fs::path& dir, const std::string& duration, const std::string& record) {
  return write_text(dir / "tree15.yaml",
                    scenario_text(kSource, "tree15",
                                  {{"duration: 120 s", "duration: " + duration},
                                   {"record_interval: 10 ms", "record_interval: " + record}}));
}

/// Ends a launcher that did not get where a test needed it (and every process of its run).
void abandon(int launcher) {
  ::kill(launcher, SIGTERM);
  wait_or_kill(launcher, std::chrono::seconds(30));
}

/// A sim-time progress line ("t = <t> / ...") at or after `from` in `file` reports t >= t_min.
bool progress_after(const fs::path& file, std::size_t from, double t_min, std::chrono::seconds timeout) {
  const auto end = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < end) {
    const std::string text = read(file);
    const auto at = text.rfind("t = ");
    if (at != std::string::npos && at >= from && std::strtod(text.c_str() + at + 4, nullptr) >= t_min) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

/// The first t of trajectory.csv's rows (after its header), or -1.
double first_t(const std::string& csv) {
  const auto nl = csv.find('\n');
  return nl == std::string::npos || nl + 1 >= csv.size() ? -1 : std::strtod(csv.c_str() + nl + 1, nullptr);
}

}  // namespace

// The records a monitor that died left are continued by its replacement: whole lines only, a
// step cut short dropped, the gaps marked before found again.
TEST(Attach, RecordsAreContinuedAfterTheLastWholeStep) {
  const fs::path dir = temp_dir("continue");
  const auto s = wingman::scenario::load_scenario((kSource / "scenarios/paper.yaml").string());
  const std::string csv = (dir / "trajectory.csv").string();
  {
    wingman::sim::TrajectoryWriter w(s, csv);
    wingman::core::Sample x;
    x.x = wingman::core::VectorXd::Zero(static_cast<Eigen::Index>(s.state_names.size()));
    x.u = wingman::core::VectorXd::Zero(static_cast<Eigen::Index>(s.input_names.size()));
    x.gain_norm = wingman::core::VectorXd::Zero(static_cast<Eigen::Index>(s.channel_names.size()));
    const std::vector<const wingman::core::Sample*> both = {&x, &x};
    for (std::int64_t k : {0, 10}) {
      x.t = static_cast<double>(k) * s.dt;
      w.write(k, both);
    }
    w.write_gap(20, {true, true});
    x.t = 50 * s.dt;
    w.write(50, both);
    x.t = 60 * s.dt;
    w.write(60, {&x, nullptr});  // as if cut short after its first row
    w.flush();
  }  // not finished: the .partial files stay, as a killed monitor leaves them
  std::string partial = read(csv + ".partial");
  partial += "0.07,lead,1,2";  // and half a line
  std::ofstream(csv + ".partial") << partial;
  wingman::sim::TrajectoryWriter again(s, csv, wingman::sim::TrajectoryWriter::Continue{});
  EXPECT_EQ(again.continued_through(), 50);
  ASSERT_EQ(again.earlier_gaps().size(), 1u);
  EXPECT_EQ(again.earlier_gaps()[0], (std::pair<std::int64_t, std::int64_t>{20, 50}));
  again.finish();
  const std::string kept = read(csv);
  EXPECT_NE(kept.find("\n0.02,lead,nan,"), std::string::npos) << kept;
  EXPECT_NE(kept.find("\n0.05,wing,"), std::string::npos) << kept;
  EXPECT_EQ(kept.find("\n0.06,"), std::string::npos) << kept;
  EXPECT_EQ(kept.find("0.07"), std::string::npos) << kept;
  const std::string gains = read(dir / "gains.csv");
  EXPECT_EQ(std::count(kept.begin(), kept.end(), '\n'), std::count(gains.begin(), gains.end(), '\n'));
  remove_if_passed(dir);
}

TEST(Attach, OptionsThatCannotCombineAreRefused) {
  for (const auto& [args, says] : std::vector<std::pair<std::vector<std::string>, std::string>>{
           {{"--take-over"}, "--take-over needs --attach RUN"},
           {{"--attach", "r", "--take-over", "--out", "x"}, "--take-over is for realtime runs"},
           {{"--attach", "r", "--run", "other"}, "--run says another run"},
       }) {
    std::vector<std::string> argv = {kMonitor, "--scenario", (kSource / "scenarios/paper.yaml").string()};
    argv.insert(argv.end(), args.begin(), args.end());
    const auto r = wingman::util::run_process(argv, "", std::chrono::seconds(30));
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE((r.out + r.err).find(says), std::string::npos) << r.out << r.err;
  }
}

// Lockstep: a monitor attached by hand (OUT/attach.sh) joins the run under way, then stops
// (SIGSTOP: as slow as can be; then SIGKILL: dead, its participant never leaves) while the run
// flies on: the run completes, and its trajectory is byte-identical to `wingman sim`'s.
TEST(Attach, LockstepAttachedMonitorNeitherChangesNorHoldsTheRun) {
  const fs::path dir = temp_dir("lockstep");
  const fs::path scenario = tree15(dir, "1200 s", "100 ms");
  const fs::path out = dir / "launcher.out", watched = dir / "attached.out";
  const int launcher = wingman::util::spawn(
      {kWingman, "run", scenario.string(), "--out", (dir / "run").string(), "--domain", "84", "--run",
       run_id("ls"), "--rt-priority", "off"},
      out.string());
  if (!wait_for_text(out, "; started (", std::chrono::seconds(120)) || !fs::exists(dir / "run/attach.sh")) {
    abandon(launcher);
    FAIL() << "the run did not start: " << read(out);
  }
  const int attached = wingman::util::spawn(
      {"sh", (dir / "run/attach.sh").string(), "--plain", "--out", (dir / "attached").string()}, watched.string());
  const bool joined = wait_for_text(watched, "attached to run " + run_id("ls") + " at step", std::chrono::seconds(60));
  ::kill(attached, SIGSTOP);
  const auto done = wait_or_kill(launcher, std::chrono::seconds(240));
  ::kill(attached, SIGKILL);
  ASSERT_TRUE(wait_or_kill(attached, std::chrono::seconds(30)).has_value());
  ASSERT_TRUE(joined) << "the attached monitor did not join: " << read(watched) << read(out);
  EXPECT_NE(read(watched).find("lockstep, domain 84, read-only"), std::string::npos) << read(watched);
  ASSERT_TRUE(done && WIFEXITED(*done)) << read(out);
  EXPECT_EQ(WEXITSTATUS(*done), 0) << read(out);
  const auto sim = wingman::util::run_process({kWingman, "sim", scenario.string(), "--out", (dir / "sim").string()},
                                              "", std::chrono::seconds(240));
  ASSERT_EQ(sim.exit_code, 0) << sim.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), read(dir / "sim/trajectory.csv")), "") << "trajectories differ";
  EXPECT_TRUE(processes_with({"--run", run_id("ls")}).empty());
  EXPECT_TRUE(processes_with({"--attach", run_id("ls")}).empty());
  remove_if_passed(dir);
}

/// `wingman run SCENARIO` in realtime (rate 2, 200 Hz publishing; domain 83) as run RUN, its
/// records in dir/run and its output in OUT; the launcher's pid.
int start_realtime(const fs::path& dir, const fs::path& scenario, const std::string& run, const fs::path& out) {
  return wingman::util::spawn({kWingman, "run", scenario.string(), "--out", (dir / "run").string(), "--domain", "83",
                               "--run", run, "--clock", "realtime", "--rate", "2", "--publish-rate", "200"},
                              out.string());
}

/// Kills (-9) the one monitor of run RUN once the launcher's output OUT says the run started and,
/// for t_min > 0, has reached sim time t_min. When that does not happen the launcher is abandoned
/// and the answer says why (the caller fails the test with it); empty when the monitor was killed.
std::optional<std::string> kill_the_monitor(int launcher, const fs::path& out, const std::string& run, double t_min) {
  const bool there = wait_for_text(out, "; started (", std::chrono::seconds(120)) &&
                     (t_min <= 0 || progress_after(out, 0, t_min, std::chrono::seconds(60)));
  const std::vector<int> monitors = monitors_of(run);
  if (!there || monitors.size() != 1u) {
    abandon(launcher);
    return "not started or no progress, or not one monitor (" + std::to_string(monitors.size()) + "): " + read(out);
  }
  ::kill(monitors[0], SIGKILL);
  return std::nullopt;
}

// Realtime: an attached monitor shows the running formation from the step it joins and leaves
// on Ctrl-C (exit 0, "detached ..."), its records marked as starting where it joined; the run
// completes as if it had never come (no gap, its own monitor's records complete).
TEST(Attach, RealtimeAttachedMonitorShowsTheRunAndDetaches) {
  const fs::path dir = temp_dir("realtime");
  const fs::path scenario = tree15(dir, "40 s", "10 ms");
  const fs::path out = dir / "launcher.out", watched = dir / "attached.out";
  const int launcher = start_realtime(dir, scenario, run_id("rt"), out);
  if (!wait_for_text(out, "; started (", std::chrono::seconds(120)) || !fs::exists(dir / "run/attach.sh")) {
    abandon(launcher);
    FAIL() << "the run did not start: " << read(out);
  }
  const int attached = wingman::util::spawn(
      {"sh", (dir / "run/attach.sh").string(), "--plain", "--out", (dir / "attached").string()}, watched.string());
  const bool joined = wait_for_text(watched, "attached to run " + run_id("rt") + " at step", std::chrono::seconds(60));
  const bool shown = joined && progress_after(watched, read(watched).find("attached to run"), 0.0, std::chrono::seconds(30));
  ::kill(attached, SIGINT);
  const auto left = wait_or_kill(attached, std::chrono::seconds(30));
  const auto done = wait_or_kill(launcher, std::chrono::seconds(180));
  const std::string said = read(watched);
  ASSERT_TRUE(joined && shown) << said << read(out);
  ASSERT_TRUE(left && WIFEXITED(*left)) << said;
  EXPECT_EQ(WEXITSTATUS(*left), 0) << said;
  EXPECT_NE(said.find("detached from run " + run_id("rt") + " at step"), std::string::npos) << said;
  EXPECT_NE(said.find("; the run goes on"), std::string::npos) << said;
  const std::string mine = read(dir / "attached/summary.json");
  EXPECT_NE(mine.find("\"status\": \"detached\""), std::string::npos) << mine;
  const auto from = mine.find("\"records_from_step\": ");
  ASSERT_NE(from, std::string::npos) << mine;
  const double joined_t = 1e-3 * std::strtod(mine.c_str() + from + 21, nullptr);
  EXPECT_GT(joined_t, 0.0) << mine;
  EXPECT_DOUBLE_EQ(first_t(read(dir / "attached/trajectory.csv")), joined_t);
  // The run: completed (0 or 1: tree15 at rate 2 need not converge), its records whole.
  ASSERT_TRUE(done && WIFEXITED(*done)) << read(out);
  EXPECT_LE(WEXITSTATUS(*done), 1) << read(out);
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"status\": \"completed\""), std::string::npos) << js;
  EXPECT_EQ(js.find("records_gap"), std::string::npos) << js;
  EXPECT_EQ(read(dir / "run/trajectory.csv").find("nan"), std::string::npos);
  EXPECT_EQ(first_t(read(dir / "run/trajectory.csv")), 0.0);
  EXPECT_TRUE(processes_with({"--run", run_id("rt")}).empty());
  remove_if_passed(dir);
}

// Realtime: the run's own monitor is killed (-9) in mid-run; the formation flies on, the
// launcher starts another that attaches and takes over the records: rows before and after a
// gap marked by rows of nan, a "records_gap" event, exit code 4 (records missing).
TEST(Attach, RealtimeMonitorKilledIsReplacedAndTheGapMarked) {
  const fs::path dir = temp_dir("replace");
  const fs::path scenario = tree15(dir, "40 s", "10 ms");
  const fs::path out = dir / "launcher.out";
  const int launcher = start_realtime(dir, scenario, run_id("rk"), out);
  if (const auto why = kill_the_monitor(launcher, out, run_id("rk"), 10.0)) FAIL() << *why;
  const auto done = wait_or_kill(launcher, std::chrono::seconds(180));
  const std::string text = read(out);
  ASSERT_TRUE(done && WIFEXITED(*done)) << text;
  EXPECT_EQ(WEXITSTATUS(*done), 4) << text;
  EXPECT_NE(text.find("warning: the monitor killed by signal 9"), std::string::npos) << text;
  EXPECT_NE(text.find("taking over the records after step"), std::string::npos) << text;
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"status\": \"completed\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"kind\": \"records_gap\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"records_complete\": false"), std::string::npos) << js;
  // Rows before the gap (from t = 0), the gap (a row of nan for every UAV), rows after it to
  // the last step.
  const std::string tr = read(dir / "run/trajectory.csv");
  EXPECT_EQ(first_t(tr), 0.0);
  const auto gap = tr.find(",lead,nan,");
  ASSERT_NE(gap, std::string::npos);
  const double gap_t = std::strtod(tr.c_str() + tr.rfind('\n', gap) + 1, nullptr);
  EXPECT_GT(gap_t, 5.0);
  EXPECT_NE(tr.find(",b22,nan,", gap), std::string::npos);
  EXPECT_NE(tr.find("\n40,b22,"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "run/gains.csv"));
  EXPECT_FALSE(fs::exists(dir / "run/trajectory.csv.partial"));
  EXPECT_NE(read(dir / "run/processes.csv").find("monitor,killed by signal 9"), std::string::npos);
  EXPECT_TRUE(processes_with({"--run", run_id("rk")}).empty());
  EXPECT_TRUE(processes_with({"--attach", run_id("rk")}).empty());
  remove_if_passed(dir);
}

// Lockstep: the records are the monitor's job; killed, it ends the run (exit 2) with what it had
// recorded kept in trajectory.csv.partial, and no process left.
TEST(Attach, LockstepMonitorKilledEndsTheRun) {
  const fs::path dir = temp_dir("lsdead");
  const fs::path scenario = tree15(dir, "1200 s", "100 ms");
  const fs::path out = dir / "launcher.out";
  const int launcher = wingman::util::spawn(
      {kWingman, "run", scenario.string(), "--out", (dir / "run").string(), "--domain", "84", "--run",
       run_id("ld"), "--rt-priority", "off"},
      out.string());
  if (const auto why = kill_the_monitor(launcher, out, run_id("ld"), 0)) FAIL() << *why;
  const auto done = wait_or_kill(launcher, std::chrono::seconds(120));
  const std::string text = read(out);
  ASSERT_TRUE(done && WIFEXITED(*done)) << text;
  EXPECT_EQ(WEXITSTATUS(*done), 2) << text;
  EXPECT_NE(text.find("error: the monitor killed by signal 9"), std::string::npos) << text;
  EXPECT_EQ(text.find("takes over"), std::string::npos) << text;
  EXPECT_TRUE(fs::exists(dir / "run/trajectory.csv.partial"));
  EXPECT_FALSE(fs::exists(dir / "run/trajectory.csv"));
  EXPECT_TRUE(processes_with({"--run", run_id("ld")}).empty());
  remove_if_passed(dir);
}

// Realtime, without security: the replacement monitor's control is the run's (its GUID prefix is
// one of those wingman run announced to the agents before they started). Interrupted, it sends
// STOP, and every agent obeys it (none drops it as a stranger's), so the run ends at once.
TEST(Attach, ReplacementMonitorsStopIsObeyed) {
  const fs::path dir = temp_dir("stop");
  const fs::path scenario = tree15(dir, "120 s", "10 ms");
  const fs::path out = dir / "launcher.out";
  const int launcher = start_realtime(dir, scenario, run_id("st"), out);
  if (const auto why = kill_the_monitor(launcher, out, run_id("st"), 4.0)) FAIL() << *why;
  const bool took_over = wait_for_text(out, "taking over the records after step", std::chrono::seconds(60));
  const std::vector<int> second = processes_with({"--attach", run_id("st"), "--take-over"});
  if (!took_over || second.size() != 1u) {
    abandon(launcher);
    FAIL() << "no replacement (" << second.size() << "): " << read(out);
  }
  ::kill(second[0], SIGINT);
  const auto done = wait_or_kill(launcher, std::chrono::seconds(60));  // 60 s of flight were left
  const std::string text = read(out);
  ASSERT_TRUE(done && WIFEXITED(*done)) << text;
  EXPECT_EQ(WEXITSTATUS(*done), 2) << text;
  for (const char* uav : {"lead", "a", "b22"}) {
    const std::string log = read(dir / "run/logs" / (std::string(uav) + ".log"));
    EXPECT_NE(log.find("stopped: interrupted"), std::string::npos) << uav << ":\n" << log;
    EXPECT_EQ(log.find("stranger"), std::string::npos) << uav << ":\n" << log;
  }
  EXPECT_TRUE(processes_with({"--run", run_id("st")}).empty());
  remove_if_passed(dir);
}
