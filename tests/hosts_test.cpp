// Across hosts, simulated on this machine: network namespaces that this test creates play the
// hosts, joined by veth pairs to a bridge in a namespace of their own (the "switch"). A formation
// is spread over them, every agent and the monitor with --transport udp (no shared memory: the
// namespaces still share /dev/shm, and Fast DDS would use it), so every sample between two
// namespaces crosses a veth pair as UDP; the veth byte counters are checked to prove it. The
// monitor's trajectory.csv must be byte-identical to `wingman sim`'s.
//
// Needs root (CAP_SYS_ADMIN, CAP_NET_ADMIN) and `ip netns`: without them the tests FAIL, saying
// so. Namespaces and links are removed at the end even on failure (RAII), every process is
// reaped, none is left. Traffic stays on this machine: the namespaces have no route out.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <thread>

#include "wingman/util/process.h"
#include "test_support.h"

using wingman::testing::remove_if_passed;

namespace fs = std::filesystem;
using wingman::util::ProcessResult;
using Clock_t = std::chrono::steady_clock;

namespace {

using wingman::testing::processes_with;
using wingman::testing::first_difference;
using wingman::testing::fresh_dir;
using wingman::testing::read;
using wingman::testing::scenario_text;
using wingman::testing::wait_for_text;
using wingman::testing::wait_or_kill;
using wingman::testing::write_text;

const fs::path kSource = WINGMAN_SOURCE_DIR;
const std::string kBin = fs::path(WINGMAN_BIN).parent_path().string();
const std::string kWingman = WINGMAN_BIN;
const std::string kAgent = kBin + "/wingman-agent";
const std::string kMonitor = kBin + "/wingman-monitor";
const std::string kLinkem = WINGMAN_LINKEM;

std::string tag(const std::string& name) { return name + "-" + std::to_string(::getpid()); }


fs::path temp_dir(const std::string& name) { return fresh_dir(fs::temp_directory_path() / ("wingman_hosts_" + tag(name))); }

std::string join(const std::vector<std::string>& v) {
  std::string s;
  for (const auto& a : v) s += (s.empty() ? "" : " ") + a;
  return s;
}

/// Runs a short command (bounded); throws with its stderr when it fails.
std::string must(const std::vector<std::string>& argv) {
  ProcessResult r = wingman::util::run_process(argv, "", std::chrono::seconds(20));
  if (r.timed_out || r.exit_code != 0)
    throw std::runtime_error("'" + join(argv) + "' failed" + (r.timed_out ? " (timed out)" : "") +
                             ": " + r.err + r.out);
  return r.out;
}

/// Kills every process left in namespace `name` (our own children: their owners reap them) and
/// deletes it; deleting a namespace destroys its veth ends, and with them their peers.
void remove_namespace(const std::string& name) {
  ProcessResult r = wingman::util::run_process({"ip", "netns", "pids", name}, "", std::chrono::seconds(10));
  std::istringstream pids(r.out);
  for (int pid = 0; pids >> pid;) ::kill(pid, SIGKILL);
  wingman::util::run_process({"ip", "netns", "del", name}, "", std::chrono::seconds(10));
}



/// Children of one test: whatever is not waited for by the end is killed and reaped.
class Children {
 public:
  Children() = default;
  Children(const Children&) = delete;
  Children& operator=(const Children&) = delete;
  ~Children() {
    for (auto& [name, pid] : pids_)
      if (pid > 0) wait_or_kill(pid, std::chrono::milliseconds(0));
  }
  void spawn(const std::string& name, const std::vector<std::string>& argv, const fs::path& log) {
    pids_[name] = wingman::util::spawn(argv, log.string());
  }
  /// Waits (bounded) for `name`; "exited with code 0" etc., or "killed: did not end in time".
  std::string wait(const std::string& name, std::chrono::milliseconds timeout) {
    int& pid = pids_.at(name);
    const auto st = wait_or_kill(pid, timeout);
    pid = -1;
    return st ? wingman::util::describe_exit(*st) : "killed: did not end in time";
  }
  /// SIGTERM, then a bounded wait (SIGKILL after it).
  std::string stop(const std::string& name) {
    ::kill(pids_.at(name), SIGTERM);
    return wait(name, std::chrono::seconds(5));
  }

 private:
  std::map<std::string, int> pids_;
};

/// `hosts` network namespaces wm<pid><tag>0.. with 10.<subnet>.0.(i+1)/24 on their veth0, lo up,
/// all joined to bridge br0 in namespace wm<pid><tag>sw. Removed (with every link) on
/// destruction, after killing whatever still runs in them (only this test starts processes in
/// them: the names hold its pid).
class Network {
 public:
  Network(const std::string& tag_letter, int hosts, int subnet, bool forward_multicast)
      : prefix_("wm" + std::to_string(::getpid()) + tag_letter), subnet_(subnet) {
    try {
      add(prefix_ + "sw");
      must({"ip", "-n", prefix_ + "sw", "link", "add", "br0", "type", "bridge"});
      if (!forward_multicast)  // a switch that does not forward multicast at all
        must({"ip", "-n", prefix_ + "sw", "link", "set", "br0", "type", "bridge", "mcast_snooping",
              "0"});
      must({"ip", "-n", prefix_ + "sw", "link", "set", "br0", "up"});
      for (int i = 0; i < hosts; ++i) {
        const std::string n = ns(i), port = "p" + std::to_string(i);
        add(n);
        // Both ends are created directly in their namespaces: no name in the root namespace.
        must({"ip", "link", "add", "veth0", "netns", n, "type", "veth", "peer", "name", port,
              "netns", prefix_ + "sw"});
        must({"ip", "-n", prefix_ + "sw", "link", "set", port, "master", "br0"});
        if (!forward_multicast)
          must({"bridge", "-n", prefix_ + "sw", "link", "set", "dev", port, "mcast_flood", "off"});
        must({"ip", "-n", prefix_ + "sw", "link", "set", port, "up"});
        must({"ip", "-n", n, "addr", "add", ip(i) + "/24", "dev", "veth0"});
        must({"ip", "-n", n, "link", "set", "veth0", "up"});
        must({"ip", "-n", n, "link", "set", "lo", "up"});
      }
    } catch (...) {
      teardown();
      throw;
    }
  }
  Network(const Network&) = delete;
  Network& operator=(const Network&) = delete;
  ~Network() { teardown(); }

  std::string ns(int i) const { return prefix_ + std::to_string(i); }
  std::string ip(int i) const {
    return "10." + std::to_string(subnet_) + ".0." + std::to_string(i + 1);
  }
  /// Bytes that namespace i's veth0 has sent ("tx") or received ("rx").
  unsigned long long bytes(int i, const std::string& dir) const {
    return std::stoull(must({"ip", "netns", "exec", ns(i), "cat",
                             "/sys/class/net/veth0/statistics/" + dir + "_bytes"}));
  }
  /// `ip netns exec NS argv...`
  std::vector<std::string> in(int i, std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {"ip", "netns", "exec", ns(i)});
    return argv;
  }
  /// Whether a named namespace exists (for the clean-up checks).
  static bool exists(const std::string& name) {
    return fs::exists(fs::path("/run/netns") / name);
  }
  const std::vector<std::string>& names() const { return made_; }

 private:
  void add(const std::string& n) {
    must({"ip", "netns", "add", n});
    made_.push_back(n);
  }
  void teardown() {
    for (auto it = made_.rbegin(); it != made_.rend(); ++it) remove_namespace(*it);
    made_.clear();
  }

  std::string prefix_;
  int subnet_;
  std::vector<std::string> made_;
};

/// The network, or a failure that says why it could not be made (never a silent skip).
std::unique_ptr<Network> make_network(const std::string& t, int hosts, int subnet, bool multicast,
                                      std::string& error) {
  try {
    return std::make_unique<Network>(t, hosts, subnet, multicast);
  } catch (const std::exception& e) {
    error = std::string("cannot create network namespaces (this test needs root and `ip netns`, "
                        "i.e. CAP_SYS_ADMIN and CAP_NET_ADMIN): ") + e.what();
    return nullptr;
  }
}

void expect_gone(const std::vector<std::string>& namespaces) {
  EXPECT_EQ(namespaces.size(), 4u);
  for (const auto& n : namespaces) EXPECT_FALSE(Network::exists(n)) << n << " is left";
}

std::string sim_trajectory(const fs::path& scenario, const fs::path& dir) {
  ProcessResult r = wingman::util::run_process(
      {kWingman, "sim", scenario.string(), "--out", (dir / "sim").string()}, "",
      std::chrono::seconds(60));
  EXPECT_EQ(r.exit_code, 0) << r.err;
  return read(dir / "sim/trajectory.csv");
}

/// "v7: all 7 UAVs ready after 0.70 s; ..." -> 0.70 (or -1 when the line is missing).
double ready_after(const std::string& monitor_out) {
  const auto at = monitor_out.find("UAVs ready after ");
  return at == std::string::npos ? -1.0 : std::strtod(monitor_out.c_str() + at + 17, nullptr);
}

const std::vector<std::string> kV7 = {"lead",   "left1",  "left2", "left3",
                                      "right1", "right2", "right3"};

struct Spread {
  std::string monitor_exit, monitor_out;
  std::map<std::string, std::string> agent_exit;
  std::vector<unsigned long long> tx, rx;  // bytes over the run, per namespace
};

/// Runs v7 over 3 namespaces: the monitor in namespace 0, UAV k in namespace k % 3, so that
/// every leader-follower edge (lead(0)->left1(1)->left2(2)->left3(0), the same on the right)
/// and every agent-monitor link but those of lead, left3 and right3 crosses namespaces.
/// `dds`: the options given to every agent and to the monitor.
Spread spread_v7(const Network& net, Children& kids, const fs::path& dir, const std::string& domain,
                 const std::string& run, const std::vector<std::string>& dds,
                 const fs::path& scenario_file = kSource / "scenarios/v7.yaml",
                 std::chrono::seconds monitor_timeout = std::chrono::seconds(60)) {
  Spread s;
  std::vector<unsigned long long> tx0, rx0;
  for (int i = 0; i < 3; ++i) {
    tx0.push_back(net.bytes(i, "tx"));
    rx0.push_back(net.bytes(i, "rx"));
  }
  const std::string scenario = scenario_file.string();
  std::vector<std::string> m = {kMonitor, "--scenario", scenario, "--domain", domain, "--run", run,
                                "--out",  (dir / "run").string(), "--plain"};
  m.insert(m.end(), dds.begin(), dds.end());
  kids.spawn("monitor", net.in(0, m), dir / "monitor.out");
  for (std::size_t k = 0; k < kV7.size(); ++k) {
    std::vector<std::string> a = {kAgent, "--scenario", scenario, "--uav", kV7[k],
                                  "--domain", domain, "--run", run};
    a.insert(a.end(), dds.begin(), dds.end());
    kids.spawn(kV7[k], net.in(static_cast<int>(k % 3), a), dir / (kV7[k] + ".log"));
  }
  s.monitor_exit = kids.wait("monitor", monitor_timeout);
  for (const auto& u : kV7) s.agent_exit[u] = kids.wait(u, std::chrono::seconds(20));
  s.monitor_out = read(dir / "monitor.out");
  for (int i = 0; i < 3; ++i) {
    s.tx.push_back(net.bytes(i, "tx") - tx0[static_cast<std::size_t>(i)]);
    s.rx.push_back(net.bytes(i, "rx") - rx0[static_cast<std::size_t>(i)]);
  }
  return s;
}

/// What must cross: every recorded step of a UAV (v7: 90 s / 10 ms + 1 = 9001) carries at least
/// its 7 states as 8-byte doubles to the monitor. Namespaces 1 and 2 hold two UAVs each.
constexpr unsigned long long kRecordBytesPerUav = 9001ull * 7ull * 8ull;

void expect_identical_and_crossed(const Spread& s, const fs::path& dir) {
  EXPECT_EQ(s.monitor_exit, "exited with code 0") << s.monitor_out;
  for (const auto& [u, e] : s.agent_exit)
    EXPECT_EQ(e, "exited with code 0") << u << ": " << read(dir / (u + ".log"));
  EXPECT_NE(s.monitor_out.find("converged: 6 of 6 followers"), std::string::npos) << s.monitor_out;
  const std::string run = read(dir / "run/trajectory.csv");
  EXPECT_GT(run.size(), 1000000u);
  EXPECT_EQ(first_difference(run, sim_trajectory(kSource / "scenarios/v7.yaml", dir)), "") << "trajectories differ";
  // The records of namespaces 1 and 2 reached the monitor over their veth pairs, not /dev/shm.
  EXPECT_GE(s.tx[1], 2 * kRecordBytesPerUav) << "namespace 1 sent too little over UDP";
  EXPECT_GE(s.tx[2], 2 * kRecordBytesPerUav) << "namespace 2 sent too little over UDP";
  EXPECT_GE(s.rx[0], 4 * kRecordBytesPerUav) << "the monitor's namespace received too little";
  std::cout << "[ hosts    ] ready after " << ready_after(s.monitor_out) << " s; veth bytes tx "
            << s.tx[0] << " / " << s.tx[1] << " / " << s.tx[2] << ", rx " << s.rx[0] << " / "
            << s.rx[1] << " / " << s.rx[2] << std::endl;
}

/// Waits (bounded) until the discovery server's log says it runs.
bool server_running(const fs::path& log) {
  const auto until = Clock_t::now() + std::chrono::seconds(10);
  while (Clock_t::now() < until) {
    if (read(log).find("Server is running") != std::string::npos) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return false;
}

}  // namespace

// Simple discovery (SPDP over multicast) across namespaces whose bridge forwards multicast. No
// multicast route is needed in the namespaces: Fast DDS 2.9 sends its multicast announcements on
// every interface (IP_MULTICAST_IF per interface), not by the routing table.
TEST(Hosts, V7AcrossNamespacesSimpleDiscoveryIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("simple");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("s", 3, 55, /*forward_multicast=*/true, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const Spread s = spread_v7(*net, kids, dir, "55", tag("hosts-simple"), {"--transport", "udp"});
    expect_identical_and_crossed(s, dir);
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-simple")}).empty());
  remove_if_passed(dir);
}

// The premise of the next test: with a bridge that drops multicast, simple discovery cannot
// cross namespaces; every process gives up after its bounded --start-timeout (exit 2).
TEST(Hosts, SimpleDiscoveryFailsWhenTheNetworkDropsMulticast) {
  const fs::path dir = temp_dir("nomcast");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("n", 3, 57, /*forward_multicast=*/false, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const Spread s = spread_v7(*net, kids, dir, "57", tag("hosts-nomcast"),
                               {"--transport", "udp", "--start-timeout", "4"});
    EXPECT_EQ(s.monitor_exit, "exited with code 2") << s.monitor_out;
    EXPECT_EQ(s.monitor_out.find("UAVs ready after"), std::string::npos) << s.monitor_out;
    for (const auto& [u, e] : s.agent_exit) EXPECT_NE(e, "exited with code 0") << u;
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-nomcast")}).empty());
  remove_if_passed(dir);
}

// A Fast DDS Discovery Server (fast-discovery-server, i.e. `fastdds discovery`) in namespace 2,
// every agent and the monitor its client; the bridge drops multicast, so discovery works only
// through the server.
TEST(Hosts, V7AcrossNamespacesWithDiscoveryServerWithoutMulticastIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("server");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("d", 3, 56, /*forward_multicast=*/false, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const std::string address = net->ip(2) + ":11811";
    kids.spawn("server",
               net->in(2, {"fast-discovery-server", "-i", "0", "-l", net->ip(2), "-p", "11811"}),
               dir / "server.log");
    ASSERT_TRUE(server_running(dir / "server.log")) << read(dir / "server.log");
    const Spread s = spread_v7(*net, kids, dir, "56", tag("hosts-server"),
                               {"--transport", "udp", "--discovery-server", address});
    expect_identical_and_crossed(s, dir);
    const std::string stopped = kids.stop("server");
    EXPECT_TRUE(stopped.rfind("exited", 0) == 0 || stopped.rfind("killed by signal 15", 0) == 0)
        << stopped;
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-server")}).empty());
  EXPECT_TRUE(processes_with({"fast-discovery-server", "-p", "11811", "-l", "10.56.0.3"}).empty());
  remove_if_passed(dir);
}

/// The host map of spread_v7: the monitor (id 1) in namespace 0, UAV k in namespace k % 3, ids
/// counted per namespace from 2 (ports are per host, so every host can start at 2).
/// The host map of spread_v7's placement; `ip(h)`: the address of namespace h.
template <class Ip>
std::string v7_hosts_at(const Ip& ip, const std::string& leave_out = "") {
  std::string map = "monitor=" + ip(0) + ":1";
  int next[3] = {2, 2, 2};
  for (std::size_t k = 0; k < kV7.size(); ++k) {
    const int h = static_cast<int>(k % 3);
    if (kV7[k] != leave_out)
      map += "," + kV7[k] + "=" + ip(h) + ":" + std::to_string(next[h]);
    ++next[h];
  }
  return map;
}

std::string v7_hosts(const Network& net, const std::string& leave_out = "") {
  return v7_hosts_at([&](int h) { return net.ip(h); }, leave_out);
}

// Discovery from the topology across namespaces whose bridge drops multicast: every process gets
// the same host map and meets by unicast only its leader, its followers and the monitor (the
// monitor meets all 7). No server, no multicast.
TEST(Hosts, V7AcrossNamespacesWithStaticDiscoveryWithoutMulticastIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("static");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("t", 3, 59, /*forward_multicast=*/false, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const Spread s = spread_v7(*net, kids, dir, "59", tag("hosts-static"),
                               {"--transport", "udp", "--discovery", "static", "--hosts", v7_hosts(*net)});
    expect_identical_and_crossed(s, dir);
    // Each agent met only its peers: left2's log names its one leader and one follower.
    EXPECT_NE(read(dir / "left2.log").find("ready: 1 reader(s) of our samples and the monitor matched, leaders matched: 1"),
              std::string::npos) << read(dir / "left2.log");
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-static")}).empty());
  remove_if_passed(dir);
}

// A host map without one UAV: that UAV's peers (its leader, its follower, the monitor) and the
// UAV itself refuse to start, naming it (the others give up after --start-timeout).
TEST(Hosts, StaticDiscoveryWithAUavMissingFromTheMapFailsNamingIt) {
  const fs::path dir = temp_dir("missing");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("m", 3, 60, /*forward_multicast=*/false, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const Spread s = spread_v7(*net, kids, dir, "60", tag("hosts-missing"),
                               {"--transport", "udp", "--discovery", "static", "--hosts",
                                v7_hosts(*net, "left2"), "--start-timeout", "3"});
    EXPECT_EQ(s.monitor_exit, "exited with code 2") << s.monitor_out;
    EXPECT_NE(s.monitor_out.find("UAV left2 is missing from the host map (a peer of monitor)"),
              std::string::npos) << s.monitor_out;
    for (const std::string u : {"left1", "left3"}) {
      EXPECT_EQ(s.agent_exit.at(u), "exited with code 2") << u;
      EXPECT_NE(read(dir / (u + ".log")).find("UAV left2 is missing from the host map (a peer of " + u + ")"),
                std::string::npos) << read(dir / (u + ".log"));
    }
    EXPECT_NE(read(dir / "left2.log").find("UAV left2 is missing from the host map:"),
              std::string::npos) << read(dir / "left2.log");
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-missing")}).empty());
  remove_if_passed(dir);
}

// `wingman run --discovery-server auto` on this host: the launcher starts its own server on
// 127.0.0.1, the paper pair is byte-identical to sim, and no server is left afterwards.
TEST(Hosts, LauncherDiscoveryServerAutoIsByteIdenticalAndLeavesNoServer) {
  const fs::path dir = temp_dir("auto");
  ProcessResult r = wingman::util::run_process(
      {kWingman, "run", (kSource / "scenarios/paper.yaml").string(), "--out",
       (dir / "run").string(), "--domain", "58", "--run", tag("hosts-auto"), "--discovery-server",
       "auto"},
      "", std::chrono::seconds(90));
  ASSERT_FALSE(r.timed_out);
  ASSERT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_NE(r.out.find("converged: 1 of 1 followers"), std::string::npos) << r.out;
  EXPECT_TRUE(read(dir / "run/trajectory.csv") ==
              sim_trajectory(kSource / "scenarios/paper.yaml", dir))
      << "trajectories differ";
  // The server it started: "Server Addresses:   UDPv4:[127.0.0.1]:PORT", with the profile the
  // launcher wrote next to its log (wingman's sync period), parsed without an error.
  const std::string log = read(dir / "run/logs/discovery-server.log");
  const std::string xml = read(dir / "run/logs/discovery-server.xml");
  EXPECT_NE(xml.find("<clientAnnouncementPeriod><sec>0</sec><nanosec>50000000</nanosec>"),
            std::string::npos) << xml;
  EXPECT_EQ(log.find("Error"), std::string::npos) << log;
  EXPECT_NE(log.find("Participant Type:   SERVER"), std::string::npos) << log;
  const std::string marker = "UDPv4:[127.0.0.1]:";
  const auto at = log.find(marker);
  ASSERT_NE(at, std::string::npos) << log;
  const std::string port = log.substr(at + marker.size(), log.find_first_not_of(
                                                              "0123456789", at + marker.size()) -
                                                              at - marker.size());
  ASSERT_FALSE(port.empty()) << log;
  EXPECT_TRUE(processes_with({"fast-discovery-server", "-l", "127.0.0.1", "-p", port}).empty())
      << "a fast-discovery-server on port " << port << " is still running";
  EXPECT_TRUE(processes_with({"--run", tag("hosts-auto")}).empty());
  remove_if_passed(dir);
}

namespace {

/// The number after `what` in wingman_linkem's closing line ("forwarded N packets ...,
/// lost L, ..."), or -1.
long long linkem_count(const std::string& out, const std::string& what) {
  const auto line = out.find("linkem: forwarded");
  if (line == std::string::npos) return -1;
  const auto at = out.find(what, line);
  return at == std::string::npos ? -1 : std::atoll(out.c_str() + at + what.size());
}

/// v7 for `seconds` of simulated time, written into `dir` (the topology path made absolute).
fs::path short_v7(const fs::path& dir, int seconds) {
  return write_text(dir / ("v7_" + std::to_string(seconds) + "s.yaml"),
                    scenario_text(kSource, "v7", {{"duration: 90 s", "duration: " + std::to_string(seconds) + " s"}}));
}

/// Every packet between the three namespaces of `net` through wingman_linkem: the namespaces
/// get a second address, 10.<subnet>.0.(i+1) on a TUN device, and the relay holds each packet
/// `delay_ms` and drops it with probability `loss` (tc netem's job; this kernel has no netem).
/// Bound on a follower's final error norm (SI units and rad) after 30 s of v7 in realtime through
/// 20 ms / 5 %: the followers end far below it (docs/performance.md#real-links; the initial errors
/// are about 2; bench/links.sh compares with a clean link), so 0.02 fails only a follower that
/// lost its leader.
constexpr double kRealtimeBound = 0.02;

struct Impaired {
  std::string ip(int i) const { return "10." + std::to_string(subnet) + ".0." + std::to_string(i + 1); }
  int subnet;
};

bool start_linkem(const Network& net, Children& kids, const Impaired& link, const fs::path& out,
                  const std::string& delay_ms, const std::string& loss) {
  std::vector<std::string> argv = {kLinkem, "--delay-ms", delay_ms, "--loss", loss, "--seed", "3"};
  for (int i = 0; i < 3; ++i) argv.insert(argv.end(), {"--ns", net.ns(i) + "=" + link.ip(i)});
  kids.spawn("linkem", argv, out);
  return wait_for_text(out, "linkem: ready", std::chrono::seconds(20));
}

}  // namespace

// A real impaired network: every packet between the hosts is delayed 20 ms one way and lost with
// probability 5 %, so RTPS has to repair what it loses. A lockstep run with full batches (1462
// steps, 160 KB a message) stays byte-identical to `wingman sim`, only slower, and sends no
// datagram larger than the link's MTU: Fast DDS fragments the messages itself
// (transport/datagram.h), so no IP fragment crosses the relay.
TEST(Hosts, V7ThroughDelayAndLossInLockstepIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("lossy");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("l", 3, 61, /*forward_multicast=*/false, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const Impaired link{161};
    ASSERT_TRUE(start_linkem(*net, kids, link, dir / "linkem.out", "20", "0.05")) << read(dir / "linkem.out");
    const fs::path scenario = short_v7(dir, 10);
    const Spread s = spread_v7(*net, kids, dir, "64", tag("hosts-lossy"),
                               {"--transport", "udp", "--discovery", "static", "--hosts",
                                v7_hosts_at([&](int h) { return link.ip(h); })},
                               scenario, std::chrono::seconds(240));
    EXPECT_EQ(kids.stop("linkem"), "exited with code 0");
    const std::string relay = read(dir / "linkem.out");
    ProcessResult sim = wingman::util::run_process({kWingman, "sim", scenario.string(), "--out", (dir / "sim").string()},
                                                   "", std::chrono::seconds(60));
    // The monitor ends as the simulator does (10 s: not every follower converged yet).
    EXPECT_EQ(s.monitor_exit, "exited with code " + std::to_string(sim.exit_code)) << s.monitor_out;
    for (const auto& [u, e] : s.agent_exit) EXPECT_EQ(e, "exited with code 0") << u << ": " << read(dir / (u + ".log"));
    const std::string run = read(dir / "run/trajectory.csv");
    EXPECT_GT(run.size(), 100000u);
    EXPECT_EQ(first_difference(run, read(dir / "sim/trajectory.csv")), "") << "trajectories differ";
    // The formation's traffic went through the relay, and it really lost packets.
    EXPECT_GT(linkem_count(relay, "forwarded "), 1000) << relay;
    EXPECT_GT(linkem_count(relay, "lost "), 10) << relay;
    EXPECT_EQ(linkem_count(relay, "fragments "), 0) << relay;
    std::cout << "[ hosts    ] lockstep through 20 ms / 5 %: " << relay.substr(relay.find("linkem: forwarded"));
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-lossy")}).empty());
  remove_if_passed(dir);
}

// The same impaired network in realtime (rate 1, 100 Hz publishing): samples come late or never,
// and the followers fly on the newest they have (docs/scenarios.md#faults). The run completes, no
// agent fails or diverges, and every follower ends close to its leader.
TEST(Hosts, V7InRealtimeThroughDelayAndLossCompletesCloseToItsLeaders) {
  const fs::path dir = temp_dir("lossyrt");
  std::vector<std::string> names;
  {
    std::string error;
    auto net = make_network("r", 3, 62, /*forward_multicast=*/false, error);
    ASSERT_TRUE(net) << error;
    names = net->names();
    Children kids;
    const Impaired link{162};
    ASSERT_TRUE(start_linkem(*net, kids, link, dir / "linkem.out", "20", "0.05")) << read(dir / "linkem.out");
    const Spread s = spread_v7(*net, kids, dir, "65", tag("hosts-lossyrt"),
                               {"--transport", "udp", "--discovery", "static", "--clock", "realtime", "--rate",
                                "1", "--publish-rate", "100", "--hosts",
                                v7_hosts_at([&](int h) { return link.ip(h); })},
                               short_v7(dir, 30), std::chrono::seconds(150));
    EXPECT_EQ(kids.stop("linkem"), "exited with code 0");
    const std::string relay = read(dir / "linkem.out");
    // Completed (0: converged, 1: not every follower within tolerance), never failed (2).
    EXPECT_TRUE(s.monitor_exit == "exited with code 0" || s.monitor_exit == "exited with code 1") << s.monitor_out;
    EXPECT_EQ(s.monitor_out.find("diverged"), std::string::npos) << s.monitor_out;
    for (const auto& [u, e] : s.agent_exit) EXPECT_EQ(e, "exited with code 0") << u << ": " << read(dir / (u + ".log"));
    EXPECT_GT(linkem_count(relay, "lost "), 10) << relay;
    // Each follower's final error norm against its leader (summary.json): bounded.
    const std::string summary = read(dir / "run/summary.json");
    int followers = 0;
    std::string errors;
    for (auto at = summary.find("\"final_error_norm\": "); at != std::string::npos;
         at = summary.find("\"final_error_norm\": ", at + 1)) {
      const std::string v = summary.substr(at + 20, 24);
      if (v.rfind("null", 0) == 0) continue;  // the lead
      ++followers;
      const double e = std::strtod(v.c_str(), nullptr);
      EXPECT_LT(e, kRealtimeBound) << summary;
      errors += " " + std::to_string(e);
    }
    EXPECT_EQ(followers, 6) << summary;
    std::cout << "[ hosts    ] realtime through 20 ms / 5 %: final error norms" << errors << "; "
              << relay.substr(relay.find("linkem: forwarded"));
  }
  expect_gone(names);
  EXPECT_TRUE(processes_with({"--run", tag("hosts-lossyrt")}).empty());
  remove_if_passed(dir);
}

namespace {

/// One network namespace whose loopback drops each UDP datagram to the RTPS ports with
/// probability `loss` (iptables' statistic match): what a lossy link does to a whole formation
/// on one host. Removed, with every process left in it, when this goes.
class LossyLoopback {
 public:
  LossyLoopback(const std::string& name, const std::string& loss) : name_(name) {
    must({"ip", "netns", "add", name_});
    made_ = true;
    must({"ip", "netns", "exec", name_, "ip", "link", "set", "lo", "up"});
    must({"ip", "netns", "exec", name_, "iptables", "-A", "INPUT", "-i", "lo", "-p", "udp", "--dport",
          "7400:65535", "-m", "statistic", "--mode", "random", "--probability", loss, "-j", "DROP"});
  }
  ~LossyLoopback() {
    if (made_) remove_namespace(name_);
  }
  LossyLoopback(const LossyLoopback&) = delete;
  LossyLoopback& operator=(const LossyLoopback&) = delete;
  /// Datagrams dropped so far (the rule's packet counter).
  long long dropped() const {
    const std::string out = must({"ip", "netns", "exec", name_, "iptables", "-L", "INPUT", "-v", "-n", "-x"});
    std::istringstream lines(out);
    std::string line;
    while (std::getline(lines, line))
      if (line.find("DROP") != std::string::npos) return std::strtoll(line.c_str(), nullptr, 10);
    return -1;
  }
  std::vector<std::string> in(std::vector<std::string> argv) const {
    argv.insert(argv.begin(), {"ip", "netns", "exec", name_});
    return argv;
  }

 private:
  std::string name_;
  bool made_ = false;
};

}  // namespace

// Lockstep through lost datagrams: a 5-UAV column whose links delay samples by 50 steps, every
// follower subscribed to every UAV ahead of it (its candidates), 1 % of the datagrams lost. A
// follower waiting for its leader's step took no other source meanwhile, so a candidate's batch
// that came late (repaired) stayed untaken and uncredited, and the chain deadlocked: uav3 waited
// for uav2, uav2 for uav1, uav1 for uav3's credit (every run of 7 before the fix, with --batch
// 512). Now the run completes, byte-identical to `wingman sim`.
TEST(Hosts, LockstepThroughOnePercentDatagramLossIsByteIdenticalToSim) {
  const fs::path dir = temp_dir("lossylo");
  const fs::path scenario = kSource / "scenarios/chain5_delay.yaml";
  std::unique_ptr<LossyLoopback> lo;
  try {
    lo = std::make_unique<LossyLoopback>(tag("lossylo"), "0.01");
  } catch (const std::exception& e) {
    FAIL() << "cannot make a namespace with a lossy loopback (needs root, `ip netns` and iptables): " << e.what();
  }
  ProcessResult r = wingman::util::run_process(
      lo->in({kWingman, "run", scenario.string(), "--out", (dir / "run").string(), "--domain", "66",
              "--run", tag("lossylo"), "--batch", "512", "--stall-timeout", "30"}),
      "", std::chrono::seconds(240));
  EXPECT_FALSE(r.timed_out);
  EXPECT_EQ(r.exit_code, 0) << r.out << r.err;
  EXPECT_GT(lo->dropped(), 10) << "the loopback lost too little to test anything";
  EXPECT_EQ(first_difference(read(dir / "run/trajectory.csv"), sim_trajectory(scenario, dir)), "") << "trajectories differ";
  std::cout << "[ hosts    ] lockstep chain5_delay through 1 % loss: " << lo->dropped() << " datagrams dropped\n";
  lo.reset();
  EXPECT_TRUE(processes_with({"--run", tag("lossylo")}).empty());
  remove_if_passed(dir);
}
