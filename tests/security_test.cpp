// Security and the boundary: `wingman security init`, secure runs, and a hostile participant
// (tests/rogue.cpp, Fast DDS through wingman's own DDS layer) that forges, garbles and
// impersonates. Real processes over real DDS, each test on its own domain (70-77, 89, 91); every wait is
// bounded, every child reaped. The OpenSSL command-line tool checks the generated files
// independently of wingman's own checks (scripts/install-deps.sh installs it; without it the
// test fails, never skips).
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <regex>
#include <string>
#include <thread>

#include "test_support.h"

using wingman::testing::remove_if_passed;
#include "wingman/util/process.h"

namespace fs = std::filesystem;
using wingman::testing::command_line;
using wingman::testing::processes_with;
using wingman::testing::first_difference;
using wingman::testing::fresh_dir;
using wingman::testing::read;
using wingman::testing::wait_for_text;
using wingman::testing::wait_or_kill;
using wingman::util::ProcessResult;
using Clock_t = std::chrono::steady_clock;

namespace {

const fs::path kSource = WINGMAN_SOURCE_DIR;
const fs::path kBin = fs::path(WINGMAN_BIN).parent_path();
const std::string kWingman = WINGMAN_BIN;
const std::string kRogue = WINGMAN_ROGUE;
const std::string kPaper = (kSource / "scenarios/paper.yaml").string();

std::string run_id(const std::string& name) { return "s-" + name + "-" + std::to_string(::getpid()); }

fs::path temp_dir(const std::string& name) {
  return fresh_dir(fs::temp_directory_path() / ("wingman_security_" + name + "_" + std::to_string(::getpid())));
}

ProcessResult run(const std::vector<std::string>& argv, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  ProcessResult r = wingman::util::run_process(argv, "", timeout);
  EXPECT_FALSE(r.timed_out) << argv[0] << " timed out";
  return r;
}

ProcessResult wingman_cmd(std::vector<std::string> args, std::chrono::seconds timeout = std::chrono::seconds(120)) {
  args.insert(args.begin(), kWingman);
  return run(args, timeout);
}

void init(const fs::path& dir, const std::string& input = kPaper, const std::string& protection = "encrypt") {
  ProcessResult r = wingman_cmd({"security", "init", input, "-o", dir.string(), "--protection", protection});
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
}

std::string sim_trajectory(const fs::path& dir) {
  ProcessResult r = wingman_cmd({"sim", kPaper, "--out", (dir / "sim").string()});
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read(dir / "sim/trajectory.csv");
}

/// The participant GUID a rogue printed ("participant <guid>").
std::string participant(const fs::path& out) {
  std::smatch m;
  const std::string text = read(out);
  return std::regex_search(text, m, std::regex("participant ([0-9a-f.]+)")) ? m[1].str() : "";
}

/// SIGTERM, then reaped (bounded).
void stop(int pid) {
  ::kill(pid, SIGTERM);
  wait_or_kill(pid, std::chrono::seconds(30));
}

bool exited_with(const std::optional<int>& st, int code) {
  return st && WIFEXITED(*st) && WEXITSTATUS(*st) == code;
}

}  // namespace

// ---- wingman security init -------------------------------------------------------------------

TEST(SecurityInit, WritesFilesOpenSslVerifiesAndKeepsKeysAcrossATopologyEdit) {
  const fs::path dir = temp_dir("init"), sec = dir / "sec";
  init(sec);
  for (const char* id : {"uav/lead", "uav/wing", "monitor", "launcher"}) {
    const fs::path p = sec / id;
    ProcessResult v = run({"openssl", "verify", "-CAfile", (sec / "ca.pem").string(), (p / "cert.pem").string()});
    EXPECT_EQ(v.exit_code, 0) << id << ": " << v.out << v.err;
    ProcessResult s = run({"openssl", "smime", "-verify", "-text", "-in", (p / "permissions.p7s").string(),
                           "-CAfile", (sec / "ca.pem").string(), "-out", (dir / "out.xml").string()});
    EXPECT_EQ(s.exit_code, 0) << id << ": " << s.err;
    std::string signed_text = read(dir / "out.xml");  // S/MIME text travels with CRLF line ends
    signed_text.erase(std::remove(signed_text.begin(), signed_text.end(), '\r'), signed_text.end());
    EXPECT_EQ(signed_text, read(p / "permissions.xml")) << id;
    ProcessResult k = run({"openssl", "pkey", "-in", (p / "key.pem").string(), "-noout", "-text"});
    EXPECT_NE(k.out.find("prime256v1"), std::string::npos) << id << ": " << k.out;
    EXPECT_EQ(fs::status(p / "key.pem").permissions() & fs::perms::all,
              fs::perms::owner_read | fs::perms::owner_write);
  }
  EXPECT_EQ(run({"openssl", "smime", "-verify", "-text", "-in", (sec / "governance.p7s").string(), "-CAfile",
                 (sec / "ca.pem").string(), "-out", "/dev/null"})
                .exit_code,
            0);
  EXPECT_NE(read(sec / "governance.xml").find("<data_protection_kind>ENCRYPT</data_protection_kind>"),
            std::string::npos);
  // The wing publishes only its own topics and its credits to its leader; reads its leader.
  const std::string wing = read(sec / "uav/wing/permissions.xml");
  EXPECT_NE(wing.find("<topic>wingman/sample/wing</topic>"), std::string::npos);
  EXPECT_NE(wing.find("<topic>wingman/consumed/lead/wing</topic>"), std::string::npos);
  EXPECT_EQ(wing.find("wingman/record/lead"), std::string::npos);
  EXPECT_EQ(wing.find("wingman/status/lead"), std::string::npos);
  EXPECT_EQ(wing.find("<topic>wingman/*"), std::string::npos);

  // A topology edit: a third UAV behind the wing. Same keys, new permissions.
  const std::string lead_key = read(sec / "uav/lead/key.pem"), wing_key = read(sec / "uav/wing/key.pem");
  const std::string ca = read(sec / "ca.pem");
  { std::ofstream(dir / "three.dot") << "digraph three {\n  lead -> wing;\n  wing -> tail;\n}\n"; }
  init(sec, (dir / "three.dot").string(), "sign");
  EXPECT_EQ(read(sec / "uav/lead/key.pem"), lead_key);
  EXPECT_EQ(read(sec / "uav/wing/key.pem"), wing_key);
  EXPECT_EQ(read(sec / "ca.pem"), ca);
  EXPECT_TRUE(fs::exists(sec / "uav/tail/key.pem"));
  EXPECT_NE(read(sec / "uav/wing/permissions.xml").find("<topic>wingman/consumed/wing/tail</topic>"),
            std::string::npos);
  EXPECT_NE(read(sec / "governance.xml").find("<metadata_protection_kind>SIGN</metadata_protection_kind>"),
            std::string::npos);
  // Back to the pair: the tail's identity goes.
  ProcessResult back = wingman_cmd({"security", "init", kPaper, "-o", sec.string()});
  EXPECT_EQ(back.exit_code, 0) << back.err;
  EXPECT_NE(back.out.find("removed " + sec.string() + "/uav/tail"), std::string::npos) << back.out;
  EXPECT_FALSE(fs::exists(sec / "uav/tail"));
  EXPECT_EQ(read(sec / "uav/wing/key.pem"), wing_key);
  remove_if_passed(dir);
}

// Permissions follow every leader a follower may take samples from (reference::LinkModel's
// candidates): backups, scheduled switch targets and the nominal grandparent (realtime falls
// back on it when an agent dies), each with its credit topic, and each such leader may read the
// credits of every one of those readers.
TEST(SecurityInit, PermissionsCoverEveryCandidateLeader) {
  const fs::path dir = temp_dir("candidates");
  auto has = [](const std::string& perms, const std::string& topic) {
    return perms.find("<topic>" + topic + "</topic>") != std::string::npos;
  };
  // A chain: the tail may fall back on the lead (grandparent).
  { std::ofstream(dir / "three.dot") << "digraph three {\n  lead -> wing;\n  wing -> tail;\n}\n"; }
  init(dir / "chain", (dir / "three.dot").string(), "none");
  const std::string tail = read(dir / "chain/uav/tail/permissions.xml");
  const std::string lead = read(dir / "chain/uav/lead/permissions.xml");
  EXPECT_TRUE(has(tail, "wingman/sample/wing") && has(tail, "wingman/sample/lead")) << tail;
  EXPECT_TRUE(has(tail, "wingman/consumed/wing/tail") && has(tail, "wingman/consumed/lead/tail")) << tail;
  EXPECT_TRUE(has(lead, "wingman/consumed/lead/wing") && has(lead, "wingman/consumed/lead/tail")) << lead;
  EXPECT_FALSE(has(lead, "wingman/sample/tail")) << lead;
  // Backups (backup9): slot reads tail, left1, right1.
  init(dir / "backup9", (kSource / "scenarios/backup9_lost.yaml").string(), "none");
  const std::string slot = read(dir / "backup9/uav/slot/permissions.xml");
  for (const char* l : {"tail", "left1", "right1"}) {
    EXPECT_TRUE(has(slot, std::string("wingman/sample/") + l)) << l << "\n" << slot;
    EXPECT_TRUE(has(slot, std::string("wingman/consumed/") + l + "/slot")) << l << "\n" << slot;
    EXPECT_TRUE(has(read(dir / "backup9/uav" / l / "permissions.xml"), std::string("wingman/consumed/") + l + "/slot"))
        << l;
  }
  // A scheduled switch (v7_switch: left3 -> right2 at 30 s), a target that is no backup.
  init(dir / "v7", (kSource / "scenarios/v7_switch.yaml").string(), "none");
  const std::string left3 = read(dir / "v7/uav/left3/permissions.xml");
  EXPECT_TRUE(has(left3, "wingman/sample/right2") && has(left3, "wingman/consumed/right2/left3")) << left3;
  EXPECT_TRUE(has(read(dir / "v7/uav/right2/permissions.xml"), "wingman/consumed/right2/left3"));
  // The launcher may publish control (START, STOP, and RUN_LOST when an agent dies).
  EXPECT_TRUE(has(read(dir / "v7/launcher/permissions.xml"), "wingman/control"));
  remove_if_passed(dir);
}

TEST(SecurityInit, RefusesABadTopologyWithExitTwo) {
  const fs::path dir = temp_dir("initbad");
  { std::ofstream(dir / "bad.dot") << "digraph bad {\n  a -> b;\n  b -> a;\n}\n"; }
  ProcessResult r = wingman_cmd({"security", "init", (dir / "bad.dot").string(), "-o", (dir / "sec").string()});
  EXPECT_EQ(r.exit_code, 2) << r.out;
  EXPECT_NE(r.err.find("bad.dot"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(dir / "sec"));
  remove_if_passed(dir);
}

// ---- secure runs ------------------------------------------------------------------------------

// A participant without credentials forging plausible samples on the lead's topic, in the run's
// partition, all through a secure run: never matched, and the run is exactly `wingman sim`'s.
TEST(Security, AStrangerIsNotMatchedAndTheSecureRunIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("stranger"), sec = dir / "sec";
  init(sec);
  const std::string rid = run_id("stranger");
  const fs::path rogue_out = dir / "rogue.out";
  const int rogue = wingman::util::spawn({kRogue, "--domain", "70", "--run", rid, "forge", "lead", "300"},
                                         rogue_out.string());
  ASSERT_TRUE(wait_for_text(rogue_out, "participant ", std::chrono::seconds(30))) << read(rogue_out);
  ProcessResult r = wingman_cmd({"run", kPaper, "--out", (dir / "run").string(), "--domain", "70", "--run", rid,
                                 "--security", sec.string()});
  stop(rogue);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(dir)), "") << "trajectories differ";
  EXPECT_NE(read(rogue_out).find("matched 0"), std::string::npos) << read(rogue_out);
  EXPECT_EQ(read(dir / "run/logs/wing.log").find("dropped"), std::string::npos);  // nothing even reached it
  EXPECT_TRUE(processes_with({"--run", rid}).empty());
  remove_if_passed(dir);
}

// Every protection level flies the same formation exactly (payload SIGN, broken in Fast DDS
// 2.9.1, is not used: see security.h).
TEST(Security, EveryProtectionGivesTheSimulatorsTrajectory) {
  const fs::path dir = temp_dir("protections");
  const std::string ref = sim_trajectory(dir);
  for (const std::string p : {"none", "sign"}) {
    const fs::path sec = dir / ("sec-" + p);
    init(sec, kPaper, p);
    const std::string rid = run_id("prot-" + p);
    ProcessResult r = wingman_cmd({"run", kPaper, "--out", (dir / p).string(), "--domain", "75", "--run", rid,
                                   "--security", sec.string(), "--stall-timeout", "20", "--start-timeout", "60"});
    EXPECT_EQ(r.exit_code, 0) << p << ": " << r.out << r.err;
    EXPECT_TRUE(read(dir / p / "trajectory.csv") == ref) << p << ": trajectories differ";
    EXPECT_EQ(r.out.find("SECURITY"), std::string::npos) << p << ": " << r.out;
    EXPECT_TRUE(processes_with({"--run", rid}).empty());
  }
  remove_if_passed(dir);
}

// A process holding the wing's identity: no writer on the lead's sample or status topic, and a
// status for the lead written on its own status topic is dropped by the monitor, which names it.
TEST(Security, ACredentialedUavCannotImpersonateAnother) {
  const fs::path dir = temp_dir("impersonate"), sec = dir / "sec";
  init(sec);
  const std::string rid = run_id("imp");
  // Static discovery, as `wingman run` uses by default (with simple discovery and security,
  // Fast DDS 2.9.1 handshakes of a few pairs sometimes never completed under load).
  const std::vector<std::string> common = {"--scenario", kPaper, "--domain", "71", "--run", rid, "--security",
                                           sec.string(), "--start-timeout", "60", "--stall-timeout", "60",
                                           "--discovery", "static"};
  const int monitor = wingman::util::spawn(
      command_line((kBin / "wingman-monitor").string(), common, {"--out", (dir / "run").string(), "--plain"}),
      (dir / "monitor.out").string());
  const fs::path rogue_out = dir / "rogue.out";
  const int rogue = wingman::util::spawn({kRogue, "--domain", "71", "--run", rid, "--security", sec.string(),
                                          "--identity", "uav/wing", "--static", kPaper, "impersonate", "wing", "lead"},
                                         rogue_out.string());
  // The forged status is in the monitor's hands before any agent starts.
  const bool delivered = wait_for_text(rogue_out, "delivered", std::chrono::seconds(90));
  std::vector<int> agents;
  if (delivered)
    for (const char* uav : {"lead", "wing"})
      agents.push_back(wingman::util::spawn(command_line((kBin / "wingman-agent").string(), common, {"--uav", uav}),
                                            (dir / (std::string(uav) + ".log")).string()));
  const auto st = wait_or_kill(monitor, std::chrono::seconds(120));
  stop(rogue);
  for (int pid : agents) wait_or_kill(pid, std::chrono::seconds(30));
  const std::string text = read(rogue_out), mon = read(dir / "monitor.out");
  ASSERT_TRUE(delivered) << text << mon;
  EXPECT_NE(text.find("writer on wingman/sample/lead: refused"), std::string::npos) << text;
  EXPECT_NE(text.find("writer on wingman/status/lead: refused"), std::string::npos) << text;
  EXPECT_TRUE(exited_with(st, 0)) << mon;
  EXPECT_NE(mon.find("dropped a message on wingman/status/wing from participant " + participant(rogue_out)),
            std::string::npos)
      << mon;
  EXPECT_NE(mon.find("status of 'lead' on wing's topic"), std::string::npos) << mon;
  EXPECT_EQ(mon.find("UAV lead failed"), std::string::npos) << mon;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(dir)), "") << "trajectories differ";
  remove_if_passed(dir);
}

// Without security, a stranger on the lead's topic sends NaN, 1e300, out-of-sequence, wrong-stride,
// wrong-size and wrong-time samples: each is dropped and counted, the stranger is named, nothing
// is taken for a divergence, and the run is exactly `wingman sim`'s.
TEST(Boundary, AStrangersBadSamplesAreDroppedCountedAndNamed) {
  const fs::path dir = temp_dir("garbage");
  const std::string rid = run_id("garbage");
  const std::vector<std::string> common = {"--scenario", kPaper, "--domain", "72", "--run", rid,
                                           "--start-timeout", "60", "--stall-timeout", "60"};
  const int monitor = wingman::util::spawn(
      command_line((kBin / "wingman-monitor").string(), common, {"--out", (dir / "run").string(), "--plain"}),
      (dir / "monitor.out").string());
  const fs::path wing_log = dir / "wing.log";
  const int wing = wingman::util::spawn(command_line((kBin / "wingman-agent").string(), common, {"--uav", "wing"}), wing_log.string());
  const fs::path rogue_out = dir / "rogue.out";
  const int rogue = wingman::util::spawn({kRogue, "--domain", "72", "--run", rid, "garbage", "lead", kPaper},
                                         rogue_out.string());
  // Every bad message is in the wing's reader before the lead sends its first sample.
  const bool sent = wait_for_text(rogue_out, "sent 7 acknowledged", std::chrono::seconds(90));
  int lead = -1;
  if (sent) lead = wingman::util::spawn(command_line((kBin / "wingman-agent").string(), common, {"--uav", "lead"}),
                                        (dir / "lead.log").string());
  const auto st = wait_or_kill(monitor, std::chrono::seconds(120));
  stop(rogue);
  const auto wst = wait_or_kill(wing, std::chrono::seconds(30));
  if (lead > 0) wait_or_kill(lead, std::chrono::seconds(30));
  const std::string log = read(wing_log), guid = participant(rogue_out);
  ASSERT_TRUE(sent) << read(rogue_out) << log;
  EXPECT_TRUE(exited_with(st, 0)) << read(dir / "monitor.out") << log;
  EXPECT_TRUE(exited_with(wst, 0)) << log;
  ASSERT_FALSE(guid.empty());
  EXPECT_NE(log.find("dropped 7 message(s) at the boundary"), std::string::npos) << log;
  for (const char* kind : {"non-finite", "out of range", "sequence", "step range", "stride", "size", "time"})
    EXPECT_NE(log.find(std::string("from participant ") + guid + ": " + kind + ":"), std::string::npos)
        << kind << "\n" << log;
  EXPECT_NE(log.find("2 writers matched on wingman/sample/lead"), std::string::npos) << log;
  EXPECT_EQ(log.find("diverged"), std::string::npos) << log;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(dir)), "") << "trajectories differ";
  remove_if_passed(dir);
}

// The fault scenarios fly secure exactly as in one process: a follower subscribes to (and
// credits) every candidate leader, the lost UAV leaves, its followers re-parent (backup9), a
// scheduled switch to a UAV that is no backup works (v7_switch).
TEST(Security, FaultScenariosFlySecureLikeSim) {
  for (const char* name : {"backup9_lost", "v7_switch"}) {
    SCOPED_TRACE(name);
    const fs::path dir = temp_dir(std::string("faults_") + name), sec = dir / "sec";
    const std::string scenario = (kSource / "scenarios" / (std::string(name) + ".yaml")).string();
    init(sec, scenario, "encrypt");
    const std::string rid = run_id(std::string("f") + name);
    ProcessResult r = wingman_cmd({"run", scenario, "--out", (dir / "run").string(), "--domain", "76", "--run", rid,
                                   "--security", sec.string(), "--start-timeout", "90", "--stall-timeout", "60"},
                                  std::chrono::seconds(300));
    EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
    ProcessResult s = wingman_cmd({"sim", scenario, "--out", (dir / "sim").string()});
    EXPECT_EQ(s.exit_code, 0) << s.err;
    EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), read(dir / "sim/trajectory.csv")), "") << "trajectories differ";
    EXPECT_NE(read(dir / "run/summary.json").find("\"events\": ["), std::string::npos);
    EXPECT_EQ(r.err.find("dropped"), std::string::npos) << r.err;  // the monitor's boundary
    for (const auto& e : fs::directory_iterator(dir / "run/logs"))  // every agent's
      EXPECT_EQ(read(e.path()).find("dropped a message"), std::string::npos) << e.path();
    EXPECT_TRUE(processes_with({"--run", rid}).empty());
    remove_if_passed(dir);
  }
}

// Without security, a stranger on control sends a RUN_LOST naming a UAV that is not in the
// topology and an unknown command, and on the wing's record topic records with an unknown event
// kind, a switch to an unknown UAV and an unknown leader: the agents and the monitor drop them,
// name the stranger, and the run is exactly `wingman sim`'s.
TEST(Boundary, AStrangersLostNoticesAndEventsAreDroppedAndNamed) {
  const fs::path dir = temp_dir("lost");
  const std::string rid = run_id("lost");
  const std::vector<std::string> common = {"--scenario", kPaper, "--domain", "77", "--run", rid,
                                           "--start-timeout", "60", "--stall-timeout", "60"};
  const fs::path mon_out = dir / "monitor.out";
  const int monitor = wingman::util::spawn(
      command_line((kBin / "wingman-monitor").string(), common, {"--out", (dir / "run").string(), "--plain"}), mon_out.string());
  const fs::path wing_log = dir / "wing.log";
  const int wing = wingman::util::spawn(command_line((kBin / "wingman-agent").string(), common, {"--uav", "wing"}), wing_log.string());
  const fs::path rogue_out = dir / "rogue.out";
  const int rogue = wingman::util::spawn({kRogue, "--domain", "77", "--run", rid, "lost", "wing", kPaper},
                                         rogue_out.string());
  const bool sent = wait_for_text(rogue_out, "sent 5 acknowledged", std::chrono::seconds(90));
  int lead = -1;
  if (sent) lead = wingman::util::spawn(command_line((kBin / "wingman-agent").string(), common, {"--uav", "lead"}),
                                        (dir / "lead.log").string());
  const auto st = wait_or_kill(monitor, std::chrono::seconds(120));
  stop(rogue);
  const auto wst = wait_or_kill(wing, std::chrono::seconds(30));
  if (lead > 0) wait_or_kill(lead, std::chrono::seconds(30));
  const std::string log = read(wing_log), mon = read(mon_out), guid = participant(rogue_out);
  ASSERT_TRUE(sent) << read(rogue_out) << mon << log;
  ASSERT_FALSE(guid.empty());
  EXPECT_TRUE(exited_with(st, 0)) << mon << log;
  EXPECT_TRUE(exited_with(wst, 0)) << log;
  const std::string from = "dropped a message on wingman/control from participant " + guid + ": ";
  for (const std::string* text : {&log, &mon}) {
    EXPECT_NE(text->find(from + "unknown UAV: RUN_LOST of 'ghost'"), std::string::npos) << *text;
    EXPECT_NE(text->find(from + "enum: command 9"), std::string::npos) << *text;
  }
  const std::string rec = "dropped a message on wingman/record/wing from participant " + guid + ": ";
  EXPECT_NE(mon.find(rec + "event: unknown kind 'bogus'"), std::string::npos) << mon;
  EXPECT_NE(mon.find(rec + "unknown UAV"), std::string::npos) << mon;
  EXPECT_EQ(mon.find("\nevent: "), std::string::npos) << mon;  // no event line, no loss was taken
  EXPECT_EQ(mon.find("lost without a plan"), std::string::npos) << mon;
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(dir)), "") << "trajectories differ";
  remove_if_passed(dir);
}

// Without security, a stranger in the run's partition forges the run's own commands (START, a
// RUN_LOST naming the wing, STOP) every 50 ms through a whole realtime `wingman run`: the agents
// and the monitor obey control only from the run's launcher and monitor (the GUID prefixes the
// launcher announced), so each drops them, names the stranger, and the run flies to the end,
// converged.
TEST(Boundary, AStrangersStopIsIgnoredNamedAndTheRunCompletes) {
  const fs::path dir = temp_dir("stop");
  const std::string rid = run_id("stop");
  const fs::path rogue_out = dir / "rogue.out";
  const int rogue = wingman::util::spawn({kRogue, "--domain", "89", "--run", rid, "stop", "wing", "300"},
                                         rogue_out.string());
  ASSERT_TRUE(wait_for_text(rogue_out, "participant ", std::chrono::seconds(30))) << read(rogue_out);
  // Simple discovery: the stranger meets every participant by multicast, as on a shared LAN.
  ProcessResult r = wingman_cmd({"run", kPaper, "--out", (dir / "run").string(), "--domain", "89", "--run", rid,
                                 "--discovery", "simple", "--clock", "realtime", "--rate", "3",
                                 "--publish-rate", "600"},
                                std::chrono::seconds(180));
  stop(rogue);
  const std::string guid = participant(rogue_out), text = read(rogue_out);
  ASSERT_FALSE(guid.empty()) << text;
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  // It reached the monitor and both agents (their control readers matched it) and kept sending.
  std::smatch m;
  ASSERT_TRUE(std::regex_search(text, m, std::regex("matched ([0-9]+)"))) << text;
  EXPECT_GE(std::stoi(m[1].str()), 3) << text;
  const std::string from = "dropped a message on wingman/control from participant " + guid + ": stranger ";
  const std::string why = ": from a participant that is neither the run's launcher nor its monitor (reason '";
  for (const char* uav : {"lead", "wing"}) {
    const std::string log = read(dir / "run/logs" / (std::string(uav) + ".log"));
    EXPECT_NE(log.find(from + "STOP" + why + "forged by a stranger')"), std::string::npos) << uav << "\n" << log;
    EXPECT_NE(log.find(from + "START" + why + "forged')"), std::string::npos) << uav << "\n" << log;
    EXPECT_NE(log.find(from + "LOST" + why + "forged')"), std::string::npos) << uav << "\n" << log;
    // Each command logged once; all counted, and the sender named in the summary.
    std::smatch d;
    ASSERT_TRUE(std::regex_search(log, d, std::regex("dropped ([0-9]+) message\\(s\\) at the boundary: ([0-9]+) "
                                                     "stranger LOST, ([0-9]+) stranger START, ([0-9]+) stranger STOP; "
                                                     "from participant\\(s\\) ([0-9a-f.]+)\n")))
        << uav << "\n" << log;
    EXPECT_EQ(d[5].str(), guid) << uav << "\n" << log;
    EXPECT_EQ(std::stoi(d[1].str()), std::stoi(d[2].str()) + std::stoi(d[3].str()) + std::stoi(d[4].str()));
    EXPECT_GE(std::stoi(d[4].str()), 1) << uav << "\n" << log;
    EXPECT_EQ(log.find("stopped"), std::string::npos) << uav << "\n" << log;
  }
  EXPECT_NE(r.err.find("stranger STOP; from participant(s) " + guid), std::string::npos) << r.err;  // the monitor's
  EXPECT_EQ(r.out.find("lost without a plan"), std::string::npos) << r.out;
  const std::string js = read(dir / "run/summary.json");
  EXPECT_NE(js.find("\"status\": \"completed\""), std::string::npos) << js;
  EXPECT_NE(js.find("\"events\": []"), std::string::npos) << js;  // no loss taken from the forged RUN_LOST
  EXPECT_NE(js.find("\"converged\": true"), std::string::npos) << js;
  EXPECT_TRUE(processes_with({"--run", rid}).empty());
  remove_if_passed(dir);
}

// With --security the same stranger (no credentials) is never even matched: the secure run is
// exactly `wingman sim`'s and no agent had anything to drop.
TEST(Security, AStrangersStopCannotEvenMatchASecureRun) {
  const fs::path dir = temp_dir("securestop"), sec = dir / "sec";
  init(sec);
  const std::string rid = run_id("securestop");
  const fs::path rogue_out = dir / "rogue.out";
  // --static: it announces itself by unicast to every participant of the run's numbering.
  const int rogue = wingman::util::spawn(
      {kRogue, "--domain", "91", "--run", rid, "--static", kPaper, "stop", "wing", "300"}, rogue_out.string());
  ASSERT_TRUE(wait_for_text(rogue_out, "participant ", std::chrono::seconds(30))) << read(rogue_out);
  ProcessResult r = wingman_cmd({"run", kPaper, "--out", (dir / "run").string(), "--domain", "91", "--run", rid,
                                 "--security", sec.string(), "--start-timeout", "60"},
                                std::chrono::seconds(180));
  stop(rogue);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(read(rogue_out).find("matched 0"), std::string::npos) << read(rogue_out);
  EXPECT_NE(read(rogue_out).find("sent 0"), std::string::npos) << read(rogue_out);
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(dir)), "") << "trajectories differ";
  for (const char* uav : {"lead", "wing"})
    EXPECT_EQ(read(dir / "run/logs" / (std::string(uav) + ".log")).find("dropped"), std::string::npos) << uav;
  EXPECT_TRUE(processes_with({"--run", rid}).empty());
  remove_if_passed(dir);
}

// In a compose file each container mounts the CA, governance and its own identity only.
TEST(Security, ComposeMountsOnlyEachContainersOwnIdentity) {
  const fs::path dir = temp_dir("compose"), sec = dir / "sec";
  init(sec);
  ProcessResult r = wingman_cmd({"compose", kPaper, "-o", (dir / "c.yml").string(), "--out", (dir / "rec").string(),
                                 "--security", sec.string()});
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const std::string y = read(dir / "c.yml");
  auto service = [&](const std::string& name) {
    const auto a = y.find("  " + name + ":\n");
    const auto b = y.find("\n  uav-", a + 1), c = y.find("\n  monitor:", a + 1);
    return y.substr(a, std::min(b, c) - a);
  };
  const std::string wing = service("uav-wing"), lead = service("uav-lead"), monitor = service("monitor");
  EXPECT_NE(wing.find(sec.string() + "/uav/wing:/security/uav/wing:ro"), std::string::npos) << wing;
  EXPECT_NE(wing.find(sec.string() + "/ca.pem:/security/ca.pem:ro"), std::string::npos) << wing;
  EXPECT_NE(wing.find("\"--security\", \"/security\""), std::string::npos) << wing;
  EXPECT_EQ(wing.find("uav/lead"), std::string::npos) << wing;
  EXPECT_EQ(lead.find("uav/wing"), std::string::npos) << lead;
  EXPECT_NE(monitor.find(sec.string() + "/monitor:/security/monitor:ro"), std::string::npos) << monitor;
  EXPECT_EQ(monitor.find("/uav/"), std::string::npos) << monitor;
  EXPECT_EQ(y.find("private"), std::string::npos);
  EXPECT_EQ(y.find("launcher"), std::string::npos);
  remove_if_passed(dir);
}

// ---- bad security folders fail at start-up, naming the file ----------------------------------

TEST(Security, BadFilesFailAtStartUpNamingTheFile) {
  const fs::path dir = temp_dir("badfiles"), good = dir / "good";
  init(good);
  init(dir / "other");
  auto copy = [&](const std::string& name) {
    const fs::path d = dir / name;
    fs::copy(good, d, fs::copy_options::recursive);
    return d;
  };
  struct Case {
    std::string name, file, why;
  };
  std::vector<Case> cases;
  {  // a permissions file edited after signing (the wing grants itself the lead's topics)
    const fs::path d = copy("tampered");
    std::string p = read(d / "uav/wing/permissions.p7s");
    p.replace(p.find("<topic>wingman/sample/wing</topic>"), 34, "<topic>wingman/sample/*</topic>   ");
    std::ofstream(d / "uav/wing/permissions.p7s", std::ios::binary) << p;
    cases.push_back({"tampered", "uav/wing/permissions.p7s", "its signature does not verify against"});
  }
  {  // an expired certificate
    const fs::path d = copy("expired");
    ProcessResult e = run({kRogue, "expire", d.string(), "uav/lead"});
    ASSERT_EQ(e.exit_code, 0) << e.err;
    cases.push_back({"expired", "uav/lead/cert.pem", "certificate has expired"});
  }
  {  // another formation's CA
    const fs::path d = copy("wrongca");
    fs::copy_file(dir / "other/ca.pem", d / "ca.pem", fs::copy_options::overwrite_existing);
    cases.push_back({"wrongca", "launcher/cert.pem", "not issued by this CA"});
  }
  {  // a missing key
    const fs::path d = copy("missing");
    fs::remove(d / "monitor/key.pem");
    cases.push_back({"missing", "monitor/key.pem", "missing"});
  }
  for (const Case& c : cases) {
    const std::string rid = run_id("bad-" + c.name);
    ProcessResult r = wingman_cmd({"run", kPaper, "--out", (dir / ("run-" + c.name)).string(), "--domain", "73",
                                   "--run", rid, "--security", (dir / c.name).string()},
                                  std::chrono::seconds(60));
    EXPECT_EQ(r.exit_code, 2) << c.name << ": " << r.out << r.err;
    EXPECT_NE(r.err.find((dir / c.name / c.file).string() + ": "), std::string::npos) << c.name << ": " << r.err;
    EXPECT_NE(r.err.find(c.why), std::string::npos) << c.name << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / ("run-" + c.name) / "logs")) << c.name << ": something started";
    EXPECT_TRUE(processes_with({"--run", rid}).empty());
  }
  // A folder made for another formation (tree15's, for the paper pair) is named as such, with
  // the UAVs it lacks and the ones it has that the formation does not, before any file check.
  init(dir / "tree15", (kSource / "scenarios/tree15.yaml").string());
  ProcessResult f = wingman_cmd({"run", kPaper, "--out", (dir / "run-tree15").string(), "--domain", "73",
                                 "--run", run_id("bad-tree15"), "--security", (dir / "tree15").string()},
                                std::chrono::seconds(60));
  EXPECT_EQ(f.exit_code, 2) << f.out << f.err;
  EXPECT_NE(f.err.find((dir / "tree15").string() + ": made for another formation? It has no identity for 1 of "
                       "the formation's 2 UAVs (wing) and holds identities of 14 UAVs the formation "
                       "does not have (a, a1, a11, a12, a2, a21, a22, b, ... (14 in all))"),
            std::string::npos)
      << f.err;
  EXPECT_EQ(f.err.find("cert.pem"), std::string::npos) << f.err;
  EXPECT_FALSE(fs::exists(dir / "run-tree15" / "logs"));
  // An agent started by hand checks its own files the same way, before any DDS entity exists.
  ProcessResult a = run({(kBin / "wingman-agent").string(), "--scenario", kPaper, "--uav", "lead", "--domain",
                         "73", "--security", (dir / "expired").string(), "--start-timeout", "5"});
  EXPECT_EQ(a.exit_code, 2);
  EXPECT_NE(a.err.find("uav/lead/cert.pem: certificate has expired"), std::string::npos) << a.err;
  EXPECT_EQ(a.term_signal, 0);
  remove_if_passed(dir);
}

TEST(Security, ADiscoveryServerWithSecurityIsRefusedSayingWhatWorks) {
  const fs::path dir = temp_dir("ds"), sec = dir / "sec";
  init(sec);
  for (const std::string server : {"auto", "127.0.0.1:11811"}) {
    ProcessResult r = wingman_cmd({"run", kPaper, "--out", (dir / "run").string(), "--domain", "74", "--security",
                                   sec.string(), "--discovery-server", server});
    EXPECT_EQ(r.exit_code, 2) << r.out << r.err;
    EXPECT_NE(r.err.find("Fast DDS 2.9 cannot secure a Discovery Server"), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("use --discovery static"), std::string::npos) << r.err;
  }
  ProcessResult m = run({(kBin / "wingman-monitor").string(), "--scenario", kPaper, "--domain", "74", "--security",
                         sec.string(), "--discovery-server", "127.0.0.1:11811", "--out", (dir / "m").string()});
  EXPECT_EQ(m.exit_code, 2);
  EXPECT_NE(m.err.find("cannot secure a Discovery Server"), std::string::npos) << m.err;
  remove_if_passed(dir);
}
