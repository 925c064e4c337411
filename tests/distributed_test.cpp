// Distributed runs: real wingman-agent and wingman-monitor processes over real DDS (Fast DDS,
// shared memory and UDP on this machine). Each test uses its own DDS domain and run id; every
// wait is bounded; every child is reaped; no process is left behind.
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
#include <iterator>
#include <map>
#include <optional>
#include <sstream>
#include <thread>

#include "wingman/util/fork_server.h"
#include "wingman/util/process.h"
#include "test_support.h"

using wingman::testing::remove_if_passed;

namespace fs = std::filesystem;
using wingman::util::ProcessResult;
using Clock_t = std::chrono::steady_clock;

namespace {

using wingman::testing::command_line;
using wingman::testing::processes_with;
using wingman::testing::first_difference;
using wingman::testing::fresh_dir;
using wingman::testing::read;
using wingman::testing::scenario_text;
using wingman::testing::write_text;
using wingman::testing::wait_for_text;
using wingman::testing::wait_or_kill;

const fs::path kSource = WINGMAN_SOURCE_DIR;
const std::string kWingman = WINGMAN_BIN;

/// A run id unique to this test process, so that test runs on one machine never share one.
std::string run_id(const std::string& name) { return "t-" + name + "-" + std::to_string(::getpid()); }


fs::path temp_dir(const std::string& name) {
  return fresh_dir(fs::temp_directory_path() / ("wingman_distributed_" + name + "_" + std::to_string(::getpid())));
}

/// Waits (bounded by `timeout`) until the launcher's output at `out` reports sim time >= `t_min`
/// seconds in the monitor's progress line ("t = <t> / <T> s ..."). Returns whether it did.
bool wait_for_progress(const fs::path& out, double t_min, std::chrono::seconds timeout) {
  const auto deadline = Clock_t::now() + timeout;
  while (Clock_t::now() < deadline) {
    const std::string text = read(out);
    const auto at = text.rfind("t = ");
    if (at != std::string::npos && std::strtod(text.c_str() + at + 4, nullptr) >= t_min) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return false;
}

ProcessResult run_wingman(const std::vector<std::string>& args, std::chrono::seconds timeout) {
  std::vector<std::string> argv{kWingman};
  argv.insert(argv.end(), args.begin(), args.end());
  ProcessResult r = wingman::util::run_process(argv, "", timeout);
  EXPECT_FALSE(r.timed_out) << "timed out";
  EXPECT_EQ(r.term_signal, 0);
  return r;
}



/// scenarios/tree15.yaml with another duration (e.g. "300 s"), written to dir.
fs::path tree15_lasting(const fs::path& dir, const std::string& duration) {
  return write_text(dir / "tree15.yaml", scenario_text(kSource, "tree15", {{"duration: 120 s", "duration: " + duration}}));
}

/// scenarios/paper.yaml with each of `edits` (text, with) applied once, written to dir/name.
fs::path edited_paper(const fs::path& dir, const std::string& name,
                      const std::vector<std::pair<std::string, std::string>>& edits) {
  return write_text(dir / name, scenario_text(kSource, "paper", edits));
}

/// scenarios/paper.yaml lasting `duration` (e.g. "10 s") with every step recorded (1 ms), in dir:
/// at a fast --rate, more recorded steps per period than one record message may hold.
fs::path paper_recording_every_step(const fs::path& dir, const std::string& duration) {
  return edited_paper(dir, "paper_every_step.yaml",
                      {{"duration: 60 s", "duration: " + duration}, {"record_interval: 10 ms", "record_interval: 1 ms"}});
}

/// The in-process reference trajectory.
std::string sim_trajectory(const std::string& scenario, const fs::path& dir) {
  ProcessResult r = run_wingman({"sim", (kSource / scenario).string(), "--out", (dir / "sim").string()},
                            std::chrono::seconds(120));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read(dir / "sim/trajectory.csv");
}

}  // namespace

TEST(Distributed, PaperRunIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("paper");
  ProcessResult r = run_wingman({"run", (kSource / "scenarios/paper.yaml").string(), "--out",
                             (dir / "run").string(), "--domain", "41", "--run", run_id("paper")},
                            std::chrono::seconds(120));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("converged: 1 of 1 followers"), std::string::npos) << r.out;
  // Not a terminal: plain output (no cursor control), with the final table's UAV row.
  EXPECT_EQ(r.out.find("\x1b["), std::string::npos);
  EXPECT_NE(r.out.find("\nwing      lead "), std::string::npos) << r.out;
  const std::string run = read(dir / "run/trajectory.csv");
  EXPECT_GT(run.size(), 1000000u);
  EXPECT_EQ(first_difference(run, sim_trajectory("scenarios/paper.yaml", dir)), "") << "trajectories differ";
  EXPECT_TRUE(read(dir / "run/gains.csv") == read(dir / "sim/gains.csv")) << "gains differ";
  const std::string summary = read(dir / "run/summary.json");
  EXPECT_NE(summary.find("\"mode\": \"lockstep\""), std::string::npos);
  EXPECT_NE(summary.find("\"status\": \"completed\""), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "run/logs/wing.log"));
  // The agents were forked from one fork server (the default), which ended with the run.
  const std::string procs = read(dir / "run/processes.csv");
  EXPECT_NE(procs.find("\nfork-server,exited with code 0,"), std::string::npos) << procs;
  EXPECT_NE(procs.find("\nwing,exited with code 0,"), std::string::npos) << procs;
  EXPECT_EQ(procs.find("discovery-server"), std::string::npos) << procs;  // static discovery: none
  EXPECT_TRUE(processes_with({"--run", run_id("paper")}).empty());
  remove_if_passed(dir);
}

// --spawn exec: every agent exec'd on its own, as before the fork server; the same bytes.
TEST(Distributed, ExecSpawnedAgentsFlyTheSameRun) {
  const fs::path dir = temp_dir("exec");
  ProcessResult r = run_wingman({"run", (kSource / "scenarios/paper.yaml").string(), "--out",
                                 (dir / "run").string(), "--domain", "52", "--run", run_id("exec"),
                                 "--spawn", "exec"},
                                std::chrono::seconds(120));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory("scenarios/paper.yaml", dir)), "")
      << "trajectories differ";
  const std::string procs = read(dir / "run/processes.csv");
  EXPECT_EQ(procs.find("fork-server"), std::string::npos) << procs;
  EXPECT_NE(procs.find("\nlead,exited with code 0,"), std::string::npos) << procs;
  EXPECT_TRUE(processes_with({"--run", run_id("exec")}).empty());
  remove_if_passed(dir);
}

// The fork server on its own: its children are the caller's (reaped here with their status),
// carry their own command line (what ps, pgrep -f and the tests above look for), write to their
// own log, and a log that cannot be written is refused before anything starts.
TEST(ForkServer, ChildrenAreTheCallersWithTheirOwnCommandLineAndLog) {
  const fs::path dir = temp_dir("forks");
  const std::string agent = (fs::path(kWingman).parent_path() / "wingman-agent").string();
  wingman::util::ForkServer forks({agent}, (dir / "server.log").string());
  // A child that waits (up to 2 s) for a monitor that never comes, then fails with exit code 2.
  const std::string id = run_id("forks");
  const int waiting = forks.spawn({agent, "--scenario", (kSource / "scenarios/paper.yaml").string(),
                                   "--uav", "lead", "--domain", "53", "--run", id,
                                   "--start-timeout", "2"},
                                  (dir / "lead.log").string());
  EXPECT_EQ(processes_with({"--run", id, "--uav", "lead"}), std::vector<int>{waiting});
  const int help = forks.spawn({agent, "--help"}, (dir / "help.log").string());
  EXPECT_THROW(forks.spawn({agent, "--help"}, (dir / "no/such/folder/x.log").string()), std::runtime_error);
  try {
    forks.spawn({agent, "--help"}, (dir / "no/such/folder/x.log").string());
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("no/such/folder/x.log"), std::string::npos) << e.what();
  }
  const auto help_status = wait_or_kill(help, std::chrono::seconds(30));
  ASSERT_TRUE(help_status);
  EXPECT_TRUE(WIFEXITED(*help_status) && WEXITSTATUS(*help_status) == 0);
  EXPECT_NE(read(dir / "help.log").find("wingman-agent: one UAV"), std::string::npos) << read(dir / "help.log");
  const auto waited = wait_or_kill(waiting, std::chrono::seconds(60));
  ASSERT_TRUE(waited);
  EXPECT_TRUE(WIFEXITED(*waited) && WEXITSTATUS(*waited) == 2) << read(dir / "lead.log");
  EXPECT_NE(read(dir / "lead.log").find("timed out after 2 s"), std::string::npos) << read(dir / "lead.log");
  forks.close();  // the server ends once its requests do
  const auto server = wait_or_kill(forks.pid(), std::chrono::seconds(30));
  ASSERT_TRUE(server);
  EXPECT_TRUE(WIFEXITED(*server) && WEXITSTATUS(*server) == 0) << read(dir / "server.log");
  EXPECT_THROW(forks.spawn({agent, "--help"}, (dir / "late.log").string()), std::runtime_error);
  remove_if_passed(dir);
}

// A fork server that died is an error naming its log, not a hang or a crash of the caller.
TEST(ForkServer, ADeadServerIsAnErrorNamingItsLog) {
  const fs::path dir = temp_dir("deadforks");
  const std::string agent = (fs::path(kWingman).parent_path() / "wingman-agent").string();
  wingman::util::ForkServer forks({agent}, (dir / "server.log").string());
  ::kill(forks.pid(), SIGKILL);
  ASSERT_TRUE(wait_or_kill(forks.pid(), std::chrono::seconds(30)));
  try {
    forks.spawn({agent, "--help"}, (dir / "help.log").string());
    ADD_FAILURE() << "spawn through a dead fork server did not throw";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find((dir / "server.log").string()), std::string::npos) << e.what();
  }
  remove_if_passed(dir);
}

TEST(Distributed, Tree15RunIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("tree15");
  ProcessResult r = run_wingman({"run", (kSource / "scenarios/tree15.yaml").string(), "--out",
                             (dir / "run").string(), "--domain", "42", "--run", run_id("tree15")},
                            std::chrono::seconds(300));
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory("scenarios/tree15.yaml", dir)), "")
      << "trajectories differ";
  EXPECT_TRUE(processes_with({"--run", run_id("tree15")}).empty());
  remove_if_passed(dir);
}

TEST(Distributed, RealtimeConvergesOnPaper) {
  const fs::path dir = temp_dir("realtime");
  // The paper pair for 90 s of sim time in 30 s of wall time, 600 Hz: in realtime the wing's q
  // error settles inside its 0.01 deg/s tolerance only late in the run (much later than in
  // lockstep), so the paper's 60 s would leave a margin of seconds that a loaded machine (ctest
  // -j2) can eat.
  const fs::path scenario = edited_paper(dir, "paper_90s.yaml", {{"duration: 60 s", "duration: 90 s"}});
  ProcessResult r = run_wingman({"run", scenario.string(), "--out",
                             (dir / "run").string(), "--domain", "43", "--run", run_id("rt"),
                             "--clock", "realtime", "--rate", "3", "--publish-rate", "600"},
                            std::chrono::seconds(120));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(read(dir / "run/summary.json").find("\"mode\": \"realtime\""), std::string::npos);
  EXPECT_NE(r.out.find("converged: 1 of 1 followers"), std::string::npos) << r.out;
  EXPECT_TRUE(processes_with({"--run", run_id("rt")}).empty());
  remove_if_passed(dir);
}

// Realtime at ten times the pace with every step recorded: 1,000 recorded steps in each 100 ms
// of wall time, more than one record message may hold (protocol::kMaxRecordSteps, the IDL's
// bound). The agents send before the bound would be passed, so the monitor drops nothing and
// writes every row (a message over the bound is dropped at the boundary, and the monitor would
// never finish).
TEST(Distributed, RealtimeAtTenTimesThePaceKeepsRecordMessagesWithinTheirBound) {
  const fs::path dir = temp_dir("rtbound");
  const fs::path scenario = paper_recording_every_step(dir, "10 s");
  ProcessResult r = run_wingman({"run", scenario.string(), "--out", (dir / "run").string(),
                                 "--domain", "79", "--run", run_id("rtbound"), "--clock",
                                 "realtime", "--rate", "10"},
                                std::chrono::seconds(120));
  EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.out << r.err;  // 1: not converged in 10 s
  EXPECT_EQ(r.out.find("dropped"), std::string::npos) << r.out;
  EXPECT_EQ(r.err.find("dropped"), std::string::npos) << r.err;
  const std::string csv = read(dir / "run/trajectory.csv");
  EXPECT_EQ(std::count(csv.begin(), csv.end(), '\n'), 2 * 10001 + 1);  // header, 2 UAVs x every step
  const std::string js = read(dir / "run/summary.json");
  EXPECT_EQ(js.find("\"held_steps\""), std::string::npos) << js;  // nothing held over: all came
  EXPECT_TRUE(processes_with({"--run", run_id("rtbound")}).empty());
  remove_if_passed(dir);
}

// A monitor that falls far behind in realtime (stopped for 10 s here, as a swapped-out or
// starved process would be) misses record messages for good: the agents' writers keep the last
// 256 (KEEP_LAST). It must hold each UAV's previous sample over the steps it missed, keep one
// row per recorded step, say how many it held, and finish. A gap at the front of an empty queue
// must not be skipped: later samples would be paired with earlier rows and the monitor would
// wait to the end of time for steps that have passed (this run would hang).
TEST(Distributed, RealtimeMonitorThatFellBehindHoldsOverWhatItMissedAndFinishes) {
  const fs::path dir = temp_dir("rtgap");
  // 120 s at ten times the pace with every step recorded: ~50 record messages a second per UAV
  // (each at most the IDL's kMaxRecordSteps), so 10 s stopped is ~500 messages, twice the 256
  // the record writers keep.
  const fs::path scenario = paper_recording_every_step(dir, "120 s");
  const std::string rid = run_id("rtgap"), bin = fs::path(kWingman).parent_path().string();
  const std::vector<std::string> common = {"--scenario", scenario.string(), "--domain", "80", "--run", rid,
                                           "--clock", "realtime", "--rate", "10", "--start-timeout", "60"};
  const int monitor = wingman::util::spawn(
      command_line(bin + "/wingman-monitor", common, {"--out", (dir / "run").string(), "--plain"}),
      (dir / "monitor.out").string());
  std::vector<int> agents;
  for (const char* uav : {"lead", "wing"})
    agents.push_back(wingman::util::spawn(command_line(bin + "/wingman-agent", common, {"--uav", uav}),
                                          (dir / (std::string(uav) + ".log")).string()));
  const bool flying = wait_for_progress(dir / "monitor.out", 1.0, std::chrono::seconds(60));
  if (flying) {
    ::kill(monitor, SIGSTOP);
    std::this_thread::sleep_for(std::chrono::seconds(10));
    ::kill(monitor, SIGCONT);
  }
  const auto st = wait_or_kill(monitor, std::chrono::seconds(120));
  for (int pid : agents) wait_or_kill(pid, std::chrono::seconds(30));
  const std::string said = read(dir / "monitor.out");
  ASSERT_TRUE(flying) << said;
  ASSERT_TRUE(st.has_value()) << "the monitor did not finish:\n" << said;
  ASSERT_TRUE(WIFEXITED(*st)) << said;
  EXPECT_TRUE(WEXITSTATUS(*st) == 0 || WEXITSTATUS(*st) == 1) << said;  // 1: not converged
  // It did miss messages (else this tested nothing), and says how many steps it held over.
  const std::string js = read(dir / "run/summary.json");
  const auto at = js.find("\"held_steps\": ");
  ASSERT_NE(at, std::string::npos) << js;
  EXPECT_GT(std::strtoll(js.c_str() + at + 14, nullptr, 10), 256) << js;
  // One row per UAV and recorded step (every step: dt = 1 ms), in step order, to the end.
  std::ifstream csv(dir / "run/trajectory.csv");
  std::string line;
  std::getline(csv, line);  // header: t,uav,...
  std::int64_t rows = 0, previous = -1;
  bool ordered = true;
  while (std::getline(csv, line)) {
    const auto step = static_cast<std::int64_t>(std::llround(std::strtod(line.c_str(), nullptr) * 1000));
    ordered = ordered && step == (rows % 2 == 0 ? previous + 1 : previous);
    previous = step;
    ++rows;
  }
  EXPECT_EQ(rows, 2 * 120001);
  EXPECT_TRUE(ordered) << "rows out of step order (or not one per UAV and step)";
  EXPECT_EQ(previous, 120000);
  EXPECT_TRUE(processes_with({"--run", rid}).empty());
  remove_if_passed(dir);
}

TEST(Distributed, KillingAnAgentIsALossTheRunSurvives) {
  const fs::path dir = temp_dir("kill");
  const fs::path out = dir / "launcher.out";
  // 300 s of sim time (a few seconds of wall time): the kill comes right after START, and a run
  // of the scenario's 120 s can be over before it (the live view prints about once a second, so
  // "t >= 1 s" may first be seen at t = 50 s or later).
  const int launcher = wingman::util::spawn(
      {kWingman, "run", tree15_lasting(dir, "300 s").string(), "--out", (dir / "run").string(),
       "--domain", "44", "--run", run_id("kill"), "--stall-timeout", "60", "--rt-priority", "off"},
      out.string());
  // Normal scheduling (--rt-priority off): a lockstep run in SCHED_RR takes both CPUs, and this
  // test process, in the normal class, can then wake too late to act before the run is over (a
  // user's Ctrl-C comes from the kernel and needs no process of theirs to run). Wait (bounded)
  // until the run has started (the monitor's START line), then kill one agent.
  const bool progressed = wait_for_text(out, "; started (", std::chrono::seconds(60));
  const std::vector<int> victim = processes_with({"--run", run_id("kill"), "--uav", "b1"});
  if (!progressed || victim.size() != 1u) {
    ::kill(launcher, SIGTERM);
    wait_or_kill(launcher, std::chrono::seconds(30));
    FAIL() << "no progress, or not one agent b1 (" << victim.size() << "): " << read(out);
  }
  ::kill(victim[0], SIGKILL);
  const auto done = wait_or_kill(launcher, std::chrono::seconds(120));
  ASSERT_TRUE(done) << "the launcher did not end: " << read(out);
  const int status = *done;
  EXPECT_TRUE(WIFEXITED(status));
  // The run completes; exit code 3: a UAV was lost without a plan.
  EXPECT_EQ(WEXITSTATUS(status), 3) << read(out);
  const std::string text = read(out);
  EXPECT_NE(text.find("warning: UAV b1: agent killed by signal 9"), std::string::npos) << text;
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"status\": \"completed\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"kind\": \"lost\",\n      \"uav\": \"b1\""), std::string::npos) << js;
  EXPECT_NE(js.find("killed by signal 9"), std::string::npos) << js;
  EXPECT_NE(js.find("\"unplanned_losses\": 1"), std::string::npos) << js;
  // Every other UAV flew to the end: the last step has a row for each of the 14 others.
  const std::string tr = read(dir / "run/trajectory.csv");
  EXPECT_NE(tr.find("\n300,b11,"), std::string::npos);
  EXPECT_NE(tr.find("\n300,b2,"), std::string::npos);
  EXPECT_EQ(tr.find("\n300,b1,"), std::string::npos);
  // Nothing is left running (the launcher reaped every child before it ended).
  EXPECT_TRUE(processes_with({"--run", run_id("kill")}).empty());
  remove_if_passed(dir);
}

// Lockstep needs no barrier: an agent flies as soon as it is ready (its leader, its followers and
// the monitor matched), and the data decide the order of every step. Here the last UAV of a
// column starts only once the lead is flying: the lead has steps done when START (every UAV
// ready) comes, and the run is still `wingman sim`'s, byte for byte.
TEST(Distributed, LockstepAgentsFlyBeforeTheLastStartsAndTheRunIsUnchanged) {
  const fs::path dir = temp_dir("rolling");
  const std::string rid = run_id("rolling"), bin = fs::path(kWingman).parent_path().string();
  const std::vector<std::string> common = {"--scenario", (kSource / "scenarios/chain5.yaml").string(),
                                           "--domain", "78", "--run", rid, "--discovery", "simple",
                                           "--start-timeout", "60", "--stall-timeout", "60"};
  const int monitor = wingman::util::spawn(
      command_line(bin + "/wingman-monitor", common, {"--out", (dir / "run").string(), "--plain"}), (dir / "monitor.out").string());
  std::vector<int> agents;
  const auto start = [&](const std::string& uav) {
    agents.push_back(wingman::util::spawn(command_line(bin + "/wingman-agent", common, {"--uav", uav}), (dir / (uav + ".log")).string()));
  };
  for (const char* uav : {"lead", "uav1", "uav2", "uav3"}) start(uav);
  // The lead is ready once uav1 and the monitor match; uav3 only once uav4 exists.
  const bool lead_ready = wait_for_text(dir / "lead.log", "ready:", std::chrono::seconds(60));
  if (lead_ready) std::this_thread::sleep_for(std::chrono::seconds(1));
  start("uav4");
  const auto st = wait_or_kill(monitor, std::chrono::seconds(120));
  for (int pid : agents) wait_or_kill(pid, std::chrono::seconds(30));
  const std::string lead = read(dir / "lead.log");
  ASSERT_TRUE(lead_ready) << lead;
  ASSERT_TRUE(st && WIFEXITED(*st)) << read(dir / "monitor.out");
  EXPECT_EQ(WEXITSTATUS(*st), 0) << read(dir / "monitor.out");
  const std::string said = "every UAV is ready (START), ";
  const auto at = lead.find(said);
  ASSERT_NE(at, std::string::npos) << lead;
  EXPECT_GT(std::strtoll(lead.c_str() + at + said.size(), nullptr, 10), 0) << lead;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory("scenarios/chain5.yaml", dir)), "")
      << "trajectories differ";
  EXPECT_TRUE(processes_with({"--run", rid}).empty());
  remove_if_passed(dir);
}

// A formation whose agents never come: the monitor gives up after --start-timeout naming the
// missing UAVs by state on one line (a 500-UAV formation's message is a line, not a page).
TEST(Distributed, NotReadyNamesTheMissingUavsByStateOnOneLine) {
  const fs::path dir = temp_dir("notready");
  const std::string monitor = (fs::path(kWingman).parent_path() / "wingman-monitor").string();
  ProcessResult r = wingman::util::run_process(
      {monitor, "--scenario", (kSource / "scenarios/tree15.yaml").string(), "--domain", "38", "--run",
       run_id("notready"), "--start-timeout", "2", "--out", (dir / "run").string(), "--plain"},
      "", std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
  EXPECT_NE(r.err.find("error: not ready after 2 s: 15 never appeared (a, a1, a11, a12, a2, a21, a22, ..., lead)\n"),
            std::string::npos) << r.err;
  remove_if_passed(dir);
}

// An agent that dies before START can never be ready: the run fails at once naming it (it
// waited for the start timeout before), and the agents that obeyed the STOP (exit code 3) are
// not reported as lost. The lead is killed as soon as its process exists: it cannot have been
// ready (READY needs the wing's reader, and the wing is forked only after the lead has its DDS
// entities), so START cannot have been sent.
TEST(Distributed, AnAgentLostBeforeStartFailsTheRunAtOnceNamingIt) {
  const fs::path dir = temp_dir("prestart");
  const fs::path out = dir / "launcher.out";
  const int launcher = wingman::util::spawn(
      {kWingman, "run", (kSource / "scenarios/paper.yaml").string(), "--out", (dir / "run").string(),
       "--domain", "54", "--run", run_id("prestart"), "--start-timeout", "100",
       "--rt-priority", "off"},  // this process must act before START: see the kill test
      out.string());
  std::vector<int> lead;
  for (int i = 0; i < 20000 && lead.empty(); ++i) {  // at most ~20 s
    lead = processes_with({"--run", run_id("prestart"), "--uav", "lead"});
    if (lead.empty()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  if (lead.size() != 1u) {
    ::kill(launcher, SIGTERM);
    wait_or_kill(launcher, std::chrono::seconds(30));
    FAIL() << "not one agent lead (" << lead.size() << "): " << read(out);
  }
  ::kill(lead[0], SIGKILL);
  const auto done = wait_or_kill(launcher, std::chrono::seconds(90));
  ASSERT_TRUE(done) << "the launcher did not end: " << read(out);
  EXPECT_TRUE(WIFEXITED(*done));
  EXPECT_EQ(WEXITSTATUS(*done), 2) << read(out);
  const std::string text = read(out);
  EXPECT_EQ(text.find("UAVs ready after"), std::string::npos) << "START was sent: " << text;
  EXPECT_NE(text.find("error: UAV lead was lost before the run started (agent killed by signal 9"),
            std::string::npos) << text;
  EXPECT_EQ(text.find("not ready after"), std::string::npos) << text;
  EXPECT_EQ(text.find("UAV wing: agent"), std::string::npos) << "wing obeyed the STOP: " << text;
  EXPECT_EQ(text.find("lost without a plan"), std::string::npos) << text;
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"status\": \"failed\""), std::string::npos) << js;
  EXPECT_TRUE(processes_with({"--run", run_id("prestart")}).empty());
  remove_if_passed(dir);
}

TEST(Distributed, MismatchedScenarioIsRefusedBeforeAnythingStarts) {
  const fs::path dir = temp_dir("refused");
  ProcessResult r = run_wingman({"run", (kSource / "tests/scenario/bad/missing_uav.yaml").string(),
                             "--out", (dir / "run").string(), "--domain", "45", "--run", run_id("bad")},
                            std::chrono::seconds(30));
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("UAV 'wing' of the topology"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "run"));  // no logs, no records: nothing started
  EXPECT_TRUE(processes_with({"--run", run_id("bad")}).empty());
  remove_if_passed(dir);
}

TEST(Distributed, TwoRunsAtOnceDoNotDisturbEachOther) {
  const fs::path dir = temp_dir("two");
  const std::string paper = (kSource / "scenarios/paper.yaml").string();
  const int a = wingman::util::spawn({kWingman, "run", paper, "--out", (dir / "a").string(),
                                      "--domain", "46", "--run", run_id("two-a")},
                                     (dir / "a.out").string());
  const int b = wingman::util::spawn({kWingman, "run", paper, "--out", (dir / "b").string(),
                                      "--domain", "46", "--run", run_id("two-b")},
                                     (dir / "b.out").string());
  for (int pid : {a, b}) {
    const auto status = wait_or_kill(pid, std::chrono::seconds(120));
    EXPECT_TRUE(status && WIFEXITED(*status) && WEXITSTATUS(*status) == 0)
        << read(dir / "a.out") << read(dir / "b.out");
  }
  const std::string ref = sim_trajectory("scenarios/paper.yaml", dir);
  EXPECT_TRUE(read(dir / "a/trajectory.csv") == ref);
  EXPECT_TRUE(read(dir / "b/trajectory.csv") == ref);
  remove_if_passed(dir);
}

TEST(Distributed, CtrlCStopsEveryProcessAndKeepsTheRecords) {
  const fs::path dir = temp_dir("sigint");
  const fs::path out = dir / "launcher.out";
  // 300 s of sim time, interrupted right after START (see the kill test above).
  const int launcher = wingman::util::spawn(
      {kWingman, "run", tree15_lasting(dir, "300 s").string(), "--out", (dir / "run").string(),
       "--domain", "47", "--run", run_id("sigint"), "--rt-priority", "off"},  // see the kill test
      out.string());
  const bool progressed = wait_for_text(out, "; started (", std::chrono::seconds(60));
  EXPECT_TRUE(progressed) << read(out);
  ::kill(launcher, SIGINT);  // what Ctrl-C sends
  const auto done = wait_or_kill(launcher, std::chrono::seconds(60));
  ASSERT_TRUE(done) << "the launcher did not end after SIGINT: " << read(out);
  const int status = *done;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 2) << read(out);
  EXPECT_NE(read(out).find("interrupted"), std::string::npos) << read(out);
  EXPECT_NE(read(dir / "run/summary.json").find("\"status\": \"failed\""), std::string::npos);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_TRUE(processes_with({"--run", run_id("sigint")}).empty());
  remove_if_passed(dir);
}

namespace {
/// summary.json without the lines that differ between modes (wall time, mode, status).
std::string comparable_summary(const std::string& js) {
  std::istringstream in(js);
  std::string line, out;
  while (std::getline(in, line))
    if (line.find("\"wall_time_s\"") == std::string::npos && line.find("\"mode\"") == std::string::npos &&
        line.find("\"status\"") == std::string::npos)
      out += line + "\n";
  return out;
}
}  // namespace

// Every shipped fault scenario: delays, seeded losses, a scheduled loss with failover, switches
// and a cut link act identically in one process and across processes (lockstep).
TEST(Faults, ShippedFaultScenariosAreByteIdenticalToSim) {
  for (const char* name : {"backup9_lost", "chain5_delay", "tree15_loss", "v7_switch"}) {
    SCOPED_TRACE(name);
    const fs::path dir = temp_dir(std::string("faults_") + name);
    const std::string scenario = std::string("scenarios/") + name + ".yaml";
    ProcessResult r = run_wingman({"run", (kSource / scenario).string(), "--out", (dir / "run").string(),
                                   "--domain", "63", "--run", run_id(name)},
                                  std::chrono::seconds(300));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(scenario, dir)), "") << "trajectories differ";
    const std::string js = read(dir / "run/summary.json");
    EXPECT_EQ(comparable_summary(js), comparable_summary(read(dir / "sim/summary.json")));
    EXPECT_NE(js.find("\"events\": ["), std::string::npos);
    EXPECT_TRUE(processes_with({"--run", run_id(name)}).empty());
    remove_if_passed(dir);
  }
}

namespace {
/// scenarios/NAME.yaml with each of `edits` (text, with) applied once, written to
/// dir/NAME_edited.yaml.
fs::path edited_scenario(const fs::path& dir, const std::string& name,
                         const std::vector<std::pair<std::string, std::string>>& edits) {
  return write_text(dir / (name + "_edited.yaml"), scenario_text(kSource, name, edits));
}

/// Runs `scenario` in lockstep (domain 86) and in process; expects both to end with
/// `exit_code` and to write the same trajectory.csv and summary.json (but for wall time, mode).
void expect_run_is_sim(const fs::path& scenario, const fs::path& dir, const std::string& id,
                       int exit_code) {
  ProcessResult r = run_wingman({"run", scenario.string(), "--out", (dir / "run").string(),
                                 "--domain", "86", "--run", run_id(id)},
                                std::chrono::seconds(300));
  EXPECT_EQ(r.exit_code, exit_code) << r.out << r.err;
  ProcessResult sim = run_wingman({"sim", scenario.string(), "--out", (dir / "sim").string()},
                                  std::chrono::seconds(120));
  EXPECT_EQ(sim.exit_code, exit_code) << sim.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), read(dir / "sim/trajectory.csv")), "")
      << "trajectories differ";
  EXPECT_EQ(comparable_summary(read(dir / "run/summary.json")),
            comparable_summary(read(dir / "sim/summary.json")));
  EXPECT_TRUE(processes_with({"--run", run_id(id)}).empty());
}
}  // namespace

// Re-parenting plans the follower's controller again with its own kind, in process and in each
// agent alike: a scheduled switch there and back (v7_switch) and a failover onto a backup
// (backup9_lost) with the fixed controller (the shipped files use the adaptive one) fly the
// same run in one process and across processes (lockstep). Exit code 1: the fixed law does not
// bring every follower within tolerance.
TEST(Faults, SwitchAndFailoverWithTheFixedControllerAreByteIdenticalToSim) {
  for (const char* name : {"v7_switch", "backup9_lost"}) {
    SCOPED_TRACE(name);
    const fs::path dir = temp_dir(std::string("fixed_") + name);
    const fs::path scenario = edited_scenario(dir, name, {{"controller: mrac", "controller: fixed"}});
    expect_run_is_sim(scenario, dir, std::string("fixed-") + name, 1);
    const std::string js = read(dir / "run/summary.json");
    EXPECT_NE(js.find("\"controller\": \"fixed\""), std::string::npos) << js;
    EXPECT_NE(js.find("\"kind\": \"switch\""), std::string::npos) << js;
    remove_if_passed(dir);
  }
}

// Dead reckoning (network: predict: model) over delayed and lossy links: every agent propagates
// its leader's sample to the step with the same tables and the same residual as `wingman sim`,
// so the lockstep run is still byte-identical (exit 1: one follower ends outside tolerance).
TEST(Faults, DeadReckoningOverDelayedLossyLinksIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("predict_model");
  const fs::path scenario = edited_scenario(
      dir, "tree15_loss", {{"  loss: 0.1\n", "  loss: 0.1\n  delay: 10 ms\n  predict: model\n"}});
  expect_run_is_sim(scenario, dir, "predict-model", 1);  // 13 of 14 within tolerance
  remove_if_passed(dir);
}

// A follower that holds on (no_leader: hold) to a leader lost as planned behind a 50 ms link:
// the samples its leader sent before it left still arrive over the delay, and the follower
// flies on each of them and then holds the last one, in one process as across processes.
TEST(Faults, HoldingOnALeaderLostBehindADelayedLinkIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("hold_delay");
  const fs::path scenario = edited_scenario(
      dir, "chain5_delay",
      {{"duration: 90 s", "duration: 30 s"},
       {"  delay: 50 ms\n", "  delay: 50 ms\n  no_leader: hold\nevents:\n  - {at: 20 s, lost: uav2}\n"}});
  expect_run_is_sim(scenario, dir, "hold-delay", 1);  // uav3 never converges on a frozen sample
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"lost_at\": 20"), std::string::npos) << js;
  remove_if_passed(dir);
}

// Re-synchronisation after a gap (reference/reference.h): the link a -> a1 of tree15 cut in
// the transient (0.2 s) and restored at 6 s, a1 holding on its last sample meanwhile (no
// failover): at the restore a1's reference starts from a1 and moves to its leader's live
// sample, in one process and in a1's agent alike (byte-identical), and every follower
// converges. Domain 98.
TEST(Faults, AGapInTheTransientIsReSynchronisedAlikeInEveryAgent) {
  const fs::path dir = temp_dir("resync");
  const fs::path scenario = edited_scenario(
      dir, "tree15",
      {{"\ndefaults:", "\nnetwork: {stale_after: 10 ms, leader_timeout: 20 s}\nevents:\n"
                       "  - {at: 0.2 s, cut: a -> a1}\n  - {at: 6 s, restore: a -> a1}\n\ndefaults:"}});
  ProcessResult r = run_wingman({"run", scenario.string(), "--out", (dir / "run").string(),
                                 "--domain", "98", "--run", run_id("resync")},
                                std::chrono::seconds(300));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;  // 0: every follower converged
  ProcessResult sim = run_wingman({"sim", scenario.string(), "--out", (dir / "sim").string()},
                                  std::chrono::seconds(120));
  EXPECT_EQ(sim.exit_code, 0) << sim.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), read(dir / "sim/trajectory.csv")), "")
      << "trajectories differ";
  EXPECT_EQ(comparable_summary(read(dir / "run/summary.json")),
            comparable_summary(read(dir / "sim/summary.json")));
  EXPECT_NE(read(dir / "run/summary.json").find("\"kind\": \"restored\""), std::string::npos);
  EXPECT_TRUE(processes_with({"--run", run_id("resync")}).empty());
  remove_if_passed(dir);
}

// The case that once blew up a cascade (docs/scenarios.md#re-synchronisation-after-a-gap): on
// the bench's generated 100-UAV tree (bench/tree_scenario.sh, so that test and bench fly the
// same formation) the link uav11 -> uav23 is cut 0.2 s into the transient and restored at 6 s,
// uav23 holding on its last sample meanwhile. With the default re-synchronisation the run stays
// finite, every follower converges (exit 0) and lockstep is byte-identical to the simulator.
// Domain 56.
TEST(Faults, ALongGapInTheTransientOfA100UavTreeConvergesAlikeInSimAndLockstep) {
  const fs::path dir = temp_dir("resync100");
  ProcessResult g = run_wingman({"topology", "generate", "--shape", "tree", "--n", "100", "-o",
                                 (dir / "tree100.dot").string()},
                                std::chrono::seconds(60));
  ASSERT_EQ(g.exit_code, 0) << g.err;
  ProcessResult y = wingman::util::run_process(
      {"bash", "-c", "source \"$0\" && tree_scenario tree100_gap tree100.dot '1 ms' '60 s' '10 ms'",
       (kSource / "bench/tree_scenario.sh").string()},
      "", std::chrono::seconds(30));
  ASSERT_EQ(y.exit_code, 0) << y.err;
  const fs::path scenario = write_text(
      dir / "tree100_gap.yaml",
      y.out + "network: {stale_after: 10 ms, leader_timeout: 20 s}\n"
              "events: [{at: 0.2 s, cut: uav11 -> uav23}, {at: 6 s, restore: uav11 -> uav23}]\n");
  ProcessResult sim = run_wingman({"sim", scenario.string(), "--out", (dir / "sim").string()},
                                  std::chrono::seconds(300));
  EXPECT_EQ(sim.exit_code, 0) << sim.out << sim.err;  // 0: finite, every follower converged
  ProcessResult r = run_wingman({"run", scenario.string(), "--out", (dir / "run").string(),
                                 "--domain", "33", "--run", run_id("resync100"), "--plain"},
                                std::chrono::seconds(600));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), read(dir / "sim/trajectory.csv")), "")
      << "trajectories differ";
  EXPECT_EQ(comparable_summary(read(dir / "run/summary.json")),
            comparable_summary(read(dir / "sim/summary.json")));
  // Above 20 UAVs the run has a Discovery Server of its own: its row, stopped once all had left.
  EXPECT_NE(read(dir / "run/processes.csv").find("\ndiscovery-server,stopped at the end,"), std::string::npos)
      << read(dir / "run/processes.csv");
  EXPECT_TRUE(processes_with({"--run", run_id("resync100")}).empty());
  remove_if_passed(dir);
}

// A scheduled loss really ends that UAV's agent process, with exit code 0 (it left as planned).
TEST(Faults, ScheduledLossEndsTheAgentProcess) {
  const fs::path dir = temp_dir("planned");
  ProcessResult r = run_wingman({"run", (kSource / "scenarios/backup9_lost.yaml").string(), "--out",
                                 (dir / "run").string(), "--domain", "64", "--run", run_id("planned")},
                                std::chrono::seconds(300));
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  const std::string procs = read(dir / "run/processes.csv");
  EXPECT_NE(procs.find("\ntail,exited with code 0,"), std::string::npos) << procs;
  const std::string log = read(dir / "run/logs/tail.log");
  EXPECT_NE(log.find("lost at step 20000 as planned"), std::string::npos) << log;
  EXPECT_EQ(log.find("done: "), std::string::npos) << log;  // it did not fly to the end
  EXPECT_NE(read(dir / "run/logs/slot.log").find("re-parented onto left1 at step 20000"), std::string::npos);
  remove_if_passed(dir);
}

// Realtime: kill -9 a random non-lead agent of the 15-UAV tree in mid-run. The run completes
// (exit code 3: a UAV lost without a plan), the victim's followers re-parent onto its leader
// (policy grandparent), having subscribed to it only then (a standby source, LeaderInput), and
// the events are in summary.json.
TEST(Faults, KillingARandomAgentInRealtimeReparentsItsFollowers) {
  const fs::path dir = temp_dir("rtkill");
  const fs::path out = dir / "launcher.out";
  const std::vector<std::string> inner = {"a", "b", "a1", "a2", "b1", "b2"};
  std::srand(static_cast<unsigned>(::getpid()));
  const std::string victim = inner[static_cast<std::size_t>(std::rand()) % inner.size()];
  const std::string parent = victim.size() == 1 ? "lead" : victim.substr(0, 1);
  // tree15 for 30 s of sim time at wall-clock pace, 500 Hz: at rate 2 / 400 Hz a deep follower
  // can diverge about 1 s in, before any kill (realtime adaptation on lagging references; see
  // the issue 10 note).
  const fs::path scenario = tree15_lasting(dir, "30 s");
  const int launcher = wingman::util::spawn(
      {kWingman, "run", scenario.string(), "--out", (dir / "run").string(), "--domain", "65",
       "--run", run_id("rtkill"), "--clock", "realtime", "--rate", "1", "--publish-rate", "500"},
      out.string());
  const bool progressed = wait_for_progress(out, 5.0, std::chrono::seconds(120));
  const std::vector<int> pids = processes_with({"--run", run_id("rtkill"), "--uav", victim});
  if (!progressed || pids.size() != 1u) {
    ::kill(launcher, SIGTERM);
    wait_or_kill(launcher, std::chrono::seconds(30));
    FAIL() << "no progress, or not one agent " << victim << " (" << pids.size() << "): " << read(out);
  }
  ::kill(pids[0], SIGKILL);
  const auto done = wait_or_kill(launcher, std::chrono::seconds(120));
  ASSERT_TRUE(done) << "the launcher did not end: " << read(out);
  EXPECT_TRUE(WIFEXITED(*done));
  EXPECT_EQ(WEXITSTATUS(*done), 3) << read(out);
  // The lead's readers at the start: its two followers, not its four grandchildren (standby).
  const std::string lead_log = read(dir / "run/logs/lead.log");
  EXPECT_NE(lead_log.find("ready: 2 reader(s) of our samples"), std::string::npos) << lead_log;
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"status\": \"completed\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"unplanned_losses\": 1"), std::string::npos) << js;
  EXPECT_NE(js.find("\"kind\": \"lost\",\n      \"uav\": \"" + victim + "\""), std::string::npos) << js;
  for (const char* tail : {"1", "2"}) {
    const std::string child = victim + tail;
    const std::string log = read(dir / "run/logs" / (child + ".log"));
    EXPECT_NE(log.find("subscribed to standby leader " + parent + " (leader " + victim + " lost)"),
              std::string::npos)
        << log;
    EXPECT_NE(js.find("\"kind\": \"switch\",\n      \"uav\": \"" + child + "\",\n      \"from\": \"" +
                      victim + "\",\n      \"to\": \"" + parent + "\""),
              std::string::npos)
        << child << "\n" << js;
    EXPECT_NE(js.find("\"id\": \"" + child + "\",\n      \"leader\": \"" + victim +
                      "\",\n      \"depth\": " + std::to_string(victim.size() + 1) +
                      ",\n      \"final_leader\": \"" + parent + "\""),
              std::string::npos)
        << child << "\n" << js;
  }
  EXPECT_TRUE(processes_with({"--run", run_id("rtkill")}).empty());
  remove_if_passed(dir);
}

namespace {

/// The fields of a /proc stat file from the third on (after the ")" that ends the command name,
/// which may hold spaces): [0] is the state, [1] the ppid, [37] rt_priority, [38] the policy.
std::vector<std::string> stat_fields(const fs::path& stat_file) {
  const std::string stat = read(stat_file);
  const auto close = stat.rfind(')');
  if (close == std::string::npos) return {};
  std::istringstream rest(stat.substr(close + 1));
  return {std::istream_iterator<std::string>(rest), {}};
}

/// The pids of `root`'s descendants (children, their children, ...), from /proc/*/stat.
std::vector<int> descendants(int root) {
  std::vector<std::pair<int, int>> parent_of;  // (pid, ppid)
  for (const auto& e : fs::directory_iterator("/proc")) {
    const std::string name = e.path().filename().string();
    if (name.find_first_not_of("0123456789") != std::string::npos) continue;
    const auto f = stat_fields(e.path() / "stat");
    if (f.size() > 1) parent_of.emplace_back(std::stoi(name), std::stoi(f[1]));
  }
  std::vector<int> out{root};
  for (std::size_t i = 0; i < out.size(); ++i)
    for (const auto& [pid, ppid] : parent_of)
      if (ppid == out[i]) out.push_back(pid);
  out.erase(out.begin());
  return out;
}

/// (rt_priority, policy) of every thread of `pid`: fields 40 and 41 of /proc/PID/task/TID/stat.
std::vector<std::pair<int, int>> thread_scheduling(int pid) {
  std::vector<std::pair<int, int>> out;
  std::error_code ec;
  for (const auto& t : fs::directory_iterator(fs::path("/proc") / std::to_string(pid) / "task", ec)) {
    const auto f = stat_fields(t.path() / "stat");
    if (f.size() > 38) out.emplace_back(std::stoi(f[37]), std::stoi(f[38]));
  }
  return out;
}

/// Whether this process may put a program in SCHED_RR at `priority` (chrt, util-linux).
bool round_robin_permitted(int priority) {
  try {
    return wingman::util::run_process({"chrt", "-r", std::to_string(priority), "true"}, "",
                                      std::chrono::seconds(10)).exit_code == 0;
  } catch (const std::exception&) {
    return false;
  }
}

}  // namespace

// --rt-priority N: the launcher, the monitor, the fork server and every agent run in SCHED_RR at
// N, each of their threads (Fast DDS's included: they inherit it); the default (auto) is
// SCHED_RR 10 in realtime and the normal class in lockstep.
TEST(Scheduling, EveryThreadOfTheRunIsRoundRobinAtTheGivenPriority) {
  if (!round_robin_permitted(7)) GTEST_SKIP() << "SCHED_RR is not permitted here (chrt -r 7 true failed)";
  const fs::path dir = temp_dir("sched");
  const fs::path out = dir / "launcher.out";
  // 60 s of sim time at ten times the pace: 6 s of wall time to look at the processes in.
  const int launcher = wingman::util::spawn(
      {kWingman, "run", edited_paper(dir, "paper.yaml", {}).string(), "--out", (dir / "run").string(),
       "--domain", "81", "--run", run_id("sched"), "--clock", "realtime", "--rate", "10",
       "--rt-priority", "7", "--plain"},
      out.string());
  const bool flying = wait_for_progress(out, 5.0, std::chrono::seconds(60));
  std::vector<int> pids = descendants(launcher);
  pids.push_back(launcher);
  std::size_t threads = 0;
  std::map<std::string, int> programs;  // comm -> processes
  for (int pid : pids) {
    std::string cmd = read(fs::path("/proc") / std::to_string(pid) / "comm");
    if (!cmd.empty() && cmd.back() == '\n') cmd.pop_back();
    ++programs[cmd];
    for (const auto& [priority, policy] : thread_scheduling(pid)) {
      ++threads;
      EXPECT_EQ(policy, 2) << "pid " << pid << " (" << cmd << "): a thread not in SCHED_RR (2)";
      EXPECT_EQ(priority, 7) << "pid " << pid << " (" << cmd << ")";
    }
  }
  const auto done = wait_or_kill(launcher, std::chrono::seconds(120));
  ASSERT_TRUE(flying) << read(out);
  ASSERT_TRUE(done && WIFEXITED(*done)) << read(out);
  EXPECT_EQ(WEXITSTATUS(*done), 0) << read(out);
  for (const char* uav : {"lead", "wing"}) {
    EXPECT_NE(read(dir / "run/logs" / (std::string(uav) + ".log")).find("scheduling: SCHED_RR priority 7"),
              std::string::npos) << uav;
  }
  // The launcher, the monitor and two agents (the fork server ends once all are started), each
  // with Fast DDS's threads.
  EXPECT_EQ(programs["wingman"], 1);
  EXPECT_EQ(programs["wingman-monitor"], 1);
  EXPECT_EQ(programs["wingman-agent"], 2);
  EXPECT_GE(threads, 4u * 3u);
  EXPECT_TRUE(processes_with({"--run", run_id("sched")}).empty());
  // Lockstep by default (auto): the normal class in every thread (a batch run leaves the machine
  // to its user), no note, byte-identical.
  ProcessResult lock = run_wingman({"run", (kSource / "scenarios/paper.yaml").string(), "--out",
                                    (dir / "lockstep").string(), "--domain", "81", "--run", run_id("sched-l")},
                                   std::chrono::seconds(120));
  EXPECT_EQ(lock.exit_code, 0) << lock.err;
  EXPECT_EQ(lock.err.find("note:"), std::string::npos) << lock.err;
  EXPECT_NE(read(dir / "lockstep/logs/lead.log").find("scheduling: normal (lockstep"), std::string::npos)
      << read(dir / "lockstep/logs/lead.log");
  EXPECT_TRUE(read(dir / "lockstep/trajectory.csv") == sim_trajectory("scenarios/paper.yaml", dir));
  // Realtime by default (auto): SCHED_RR 10 (10 s of the paper at ten times the pace).
  const fs::path short_paper = edited_paper(dir, "paper10.yaml", {{"duration: 60 s", "duration: 10 s"}});
  ProcessResult rt = run_wingman({"run", short_paper.string(), "--out", (dir / "realtime").string(),
                                  "--domain", "81", "--run", run_id("sched-r"), "--clock", "realtime",
                                  "--rate", "10"},
                                 std::chrono::seconds(120));
  EXPECT_TRUE(rt.exit_code == 0 || rt.exit_code == 1) << rt.err;  // 1: not converged in 10 s
  EXPECT_NE(read(dir / "realtime/logs/lead.log").find("scheduling: SCHED_RR priority 10"), std::string::npos)
      << read(dir / "realtime/logs/lead.log");
  remove_if_passed(dir);
}

// Where SCHED_RR is refused: an explicit --rt-priority fails before anything starts, naming the
// option and what it takes; the default (auto) says so once and runs normally.
TEST(Scheduling, RefusedRoundRobinFailsAnExplicitPriorityAndTheDefaultRunsNormally) {
  std::vector<std::string> refuse;  // the prefix that takes the right away
  if (::geteuid() == 0) {
    if (!fs::exists("/usr/bin/setpriv")) GTEST_SKIP() << "root without setpriv: SCHED_RR cannot be refused";
    refuse = {"/usr/bin/setpriv", "--inh-caps=-sys_nice", "--bounding-set=-sys_nice"};
  } else if (round_robin_permitted(20)) {
    GTEST_SKIP() << "SCHED_RR is permitted to this user (RLIMIT_RTPRIO)";
  }
  const fs::path dir = temp_dir("nosched");
  const std::string paper = (kSource / "scenarios/paper.yaml").string();
  auto run = [&](const std::vector<std::string>& args) {
    std::vector<std::string> argv = refuse;
    argv.push_back(kWingman);
    argv.insert(argv.end(), args.begin(), args.end());
    return wingman::util::run_process(argv, "", std::chrono::seconds(120));
  };
  const ProcessResult bad = run({"run", paper, "--out", (dir / "bad").string(), "--domain", "82",
                                 "--run", run_id("nosched-bad"), "--rt-priority", "20"});
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
  EXPECT_NE(bad.err.find("--rt-priority 20: SCHED_RR priority 20 refused"), std::string::npos) << bad.err;
  EXPECT_NE(bad.err.find("CAP_SYS_NICE"), std::string::npos) << bad.err;
  EXPECT_FALSE(fs::exists(dir / "bad"));  // nothing started
  // Realtime: 10 s of the paper at ten times the pace.
  const fs::path scenario = edited_paper(dir, "paper10.yaml", {{"duration: 60 s", "duration: 10 s"}});
  const ProcessResult normal = run({"run", scenario.string(), "--out", (dir / "run").string(), "--domain", "82",
                                    "--run", run_id("nosched"), "--clock", "realtime", "--rate", "10"});
  EXPECT_TRUE(normal.exit_code == 0 || normal.exit_code == 1) << normal.out << normal.err;  // 1: not converged in 10 s
  EXPECT_NE(normal.err.find("note: SCHED_RR priority 10 refused"), std::string::npos) << normal.err;
  EXPECT_NE(read(dir / "run/logs/wing.log").find("scheduling: normal (SCHED_RR priority 10 refused"),
            std::string::npos);
  EXPECT_NE(read(dir / "run/summary.json").find("\"status\": \"completed\""), std::string::npos);
  EXPECT_TRUE(processes_with({"--run", run_id("nosched")}).empty());
  remove_if_passed(dir);
}
