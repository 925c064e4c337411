// `wingman run SCENARIO`: starts one wingman-agent per UAV and a wingman-monitor as child
// processes, forwards Ctrl-C, reaps every child and returns the monitor's exit code. The monitor
// starts the run once every agent is READY. When an agent dies, the launcher publishes a STOP
// naming it (the monitor reports it and keeps what was recorded), stops the others, and leaves
// nothing running.
#include "run_cmd.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <fcntl.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <sstream>
#include <map>
#include <memory>
#include <thread>

#include "wingman/transport/participant.h"
#include "options.h"
#include "wingman/protocol/codec.h"
#include "wingman/runtime/options.h"
#include "wingman/runtime/process.h"
#include "wingman/security/security.h"
#include "wingman/scenario/scenario.h"
#include "errors.h"
#include "plot_cmd.h"
#include "wingman/util/fork_server.h"
#include "wingman/util/process.h"

namespace wingman::cli {
namespace fs = std::filesystem;
using Clock_t = std::chrono::steady_clock;

namespace {

volatile std::sig_atomic_t g_interrupt = 0;
void on_signal(int) { g_interrupt = 1; }

struct Child {
  std::string name;  ///< UAV id, "monitor" or "fork-server"
  std::string log;
  bool running = true;
  bool reported = false;  ///< its death was reported as a loss during the run
  int status = 0;
  rusage usage{};    ///< what wait4 reported when it was reaped
  bool uav = true;   ///< an agent (not the monitor or the fork server)
};

double seconds(const timeval& t) { return static_cast<double>(t.tv_sec) + 1e-6 * static_cast<double>(t.tv_usec); }

/// OUT/processes.csv: one row per process of the run (the monitor, the fork server the agents
/// were forked from, then the agents in topological order): its exit, CPU time [s] and peak
/// resident memory [KiB], from wait4. The fork server's row holds what starting them cost it
/// (its exec and linking once, two forks per agent); an agent's row what it cost from its fork.
void write_processes_csv(const fs::path& path, const std::map<int, Child>& children,
                         const std::vector<int>& order) {
  std::string csv = "process,exit,user_s,sys_s,max_rss_kib\n";
  for (int pid : order) {
    const Child& c = children.at(pid);
    char row[256];
    std::snprintf(row, sizeof row, ",%s,%.3f,%.3f,%ld\n",
                  c.running ? "running" : util::describe_exit(c.status).c_str(),
                  seconds(c.usage.ru_utime), seconds(c.usage.ru_stime), c.usage.ru_maxrss);
    csv += c.name + row;
  }
  util::write_file_atomic(path.string(), csv);
}

/// A UDP port on 127.0.0.1 that is free now (the kernel's pick for port 0).
std::uint16_t free_udp_port() {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) throw std::runtime_error("cannot open a UDP socket to find a free port");
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof a;
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0 &&
                  ::getsockname(fd, reinterpret_cast<sockaddr*>(&a), &len) == 0;
  ::close(fd);
  if (!ok) throw std::runtime_error("cannot find a free UDP port on 127.0.0.1");
  return ntohs(a.sin_port);
}

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// `--discovery-server auto`: a Fast DDS Discovery Server of the run's own (fast-discovery-server,
/// the program `fastdds discovery` runs) on 127.0.0.1 and a free UDP port, started before the
/// agents and stopped after them.
class LocalDiscoveryServer {
 public:
  explicit LocalDiscoveryServer(const fs::path& log) : log_(log) {
    const std::uint16_t port = free_udp_port();
    address_ = "127.0.0.1:" + std::to_string(port);
    // Its profile (wingman's sync period and buffers) next to its log, for whoever looks.
    const fs::path xml = fs::path(log).replace_extension(".xml");
    util::write_file_atomic(xml.string(), transport::discovery_server_xml());
    pid_ = util::spawn({"fast-discovery-server", "-i", "0", "-l", "127.0.0.1", "-p",
                        std::to_string(port), "-x", xml.string()},
                       log.string());
    const auto deadline = Clock_t::now() + std::chrono::seconds(10);
    for (;;) {  // ready when it says so; refuse when it exits or stays silent
      if (read_text(log).find("Server is running") != std::string::npos) return;
      int st = 0;
      if (::waitpid(pid_, &st, WNOHANG) == pid_) {
        pid_ = -1;
        throw std::runtime_error("the discovery server (fast-discovery-server on " + address_ + ") " +
                                 util::describe_exit(st) + ": " + read_text(log));
      }
      if (Clock_t::now() > deadline) {
        stop();
        throw std::runtime_error("the discovery server on " + address_ +
                                 " did not report ready within 10 s (log: " + log.string() + ")");
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  ~LocalDiscoveryServer() { stop(); }
  LocalDiscoveryServer(const LocalDiscoveryServer&) = delete;
  LocalDiscoveryServer& operator=(const LocalDiscoveryServer&) = delete;
  const std::string& address() const { return address_; }
  int pid() const { return pid_; }
  /// The launcher's wait loop reaped it: it died during the run.
  void reaped() { pid_ = -1; }
  /// SIGTERM, up to 3 s, then SIGKILL; always reaped.
  void stop() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGTERM);
    const auto until = Clock_t::now() + std::chrono::seconds(3);
    int st = 0;
    while (::waitpid(pid_, &st, WNOHANG) != pid_) {
      if (Clock_t::now() > until) {
        ::kill(pid_, SIGKILL);
        ::waitpid(pid_, &st, 0);
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
    pid_ = -1;
  }

 private:
  fs::path log_;
  std::string address_;
  int pid_ = -1;
};

/// Static discovery: a block of `count` participant ids, from a multiple of kIdChunk, that no
/// other `wingman run` on this host and domain holds (a lock file per chunk of ids, held by
/// flock for the launcher's lifetime, so a run that dies frees it) and whose UDP ports are free
/// now (nothing else, e.g. processes started by hand, listens on them). Keeps the lock files'
/// descriptors open in `locks`. Throws std::runtime_error when no block fits the port range.
constexpr int kIdChunk = 16;

bool udp_port_free(int port) {
  const int fd = ::socket(AF_INET, SOCK_DGRAM, 0);
  if (fd < 0) return false;
  sockaddr_in a{};
  a.sin_family = AF_INET;
  a.sin_addr.s_addr = htonl(INADDR_ANY);
  a.sin_port = htons(static_cast<std::uint16_t>(port));
  const bool ok = ::bind(fd, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
  ::close(fd);
  return ok;
}

int claim_id_base(int domain, int count, std::vector<int>& locks) {
  const int chunks = (count + kIdChunk - 1) / kIdChunk;
  const fs::path dir = fs::temp_directory_path() / "wingman-participant-ids";
  std::error_code ec;
  fs::create_directories(dir, ec);
  for (int first = 0;; ++first) {
    const int base = first * kIdChunk;
    if (7411 + 250 * domain + 2 * (base + count - 1) > 65535)
      throw std::runtime_error("no free block of " + std::to_string(count) +
                               " participant ids on domain " + std::to_string(domain) +
                               " (other runs hold them, or the ports pass 65535)");
    std::vector<int> held;
    bool ok = true;
    for (int c = first; ok && c < first + chunks; ++c) {
      const fs::path f = dir / ("domain" + std::to_string(domain) + "-chunk" + std::to_string(c) + ".lock");
      const int fd = ::open(f.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0666);
      if (fd < 0 || ::flock(fd, LOCK_EX | LOCK_NB) != 0) {
        if (fd >= 0) ::close(fd);
        ok = false;
        break;
      }
      held.push_back(fd);
    }
    for (int id = base; ok && id < base + count; ++id) {
      const int port = 7410 + 250 * domain + 2 * id;
      ok = udp_port_free(port) && udp_port_free(port + 1);
    }
    if (ok) {
      locks.insert(locks.end(), held.begin(), held.end());
      return base;
    }
    for (int fd : held) ::close(fd);
  }
}

/// Static discovery: a peer listens where the topology's participant id says (7410 + 250 D + 2 id
/// and the next port); a port inside the kernel's ephemeral range can be taken, after the
/// launcher found it free, by any process's outgoing socket (Fast DDS's own among them), and
/// that peer is then never discovered. Seen as a pair "not discovered" by each other for 120 s,
/// 4 times, every time on domain 160 or 162 (ports 47410+), never on a lower one (the tests use
/// domains below 102 since). Warns when the block of ids [base, base + count) reaches into it.
void warn_if_ephemeral(int domain, int base, int count) {
  int lo = 0, hi = 0;
  std::ifstream in("/proc/sys/net/ipv4/ip_local_port_range");
  if (!(in >> lo >> hi)) return;
  const int first = 7410 + 250 * domain + 2 * base, last = 7411 + 250 * domain + 2 * (base + count - 1);
  if (last < lo || first > hi) return;
  std::cerr << "warning: --domain " << domain << " with static discovery: ports " << first << " - "
            << last << " reach into the ephemeral port range " << lo << " - " << hi
            << " (net.ipv4.ip_local_port_range), where any outgoing socket may take one and its "
               "participant is then never discovered; use a domain of at most "
            << (lo - 7412 - 2 * (base + count)) / 250 << ", or reserve the ports "
               "(net.ipv4.ip_local_reserved_ports)\n";
}

/// An agent's wait status that is no loss: its run completed (0), or it obeyed a STOP (3: the
/// monitor reports why).
bool agent_ended_well(int status) {
  return WIFEXITED(status) && (WEXITSTATUS(status) == 0 || WEXITSTATUS(status) == 3);
}

/// Runs the formation; fills in o.out (the records' folder) and o.dds.run when they were empty.
/// `wingman run` flies formations of at most this many UAVs with static discovery by default
/// (larger ones through a Discovery Server of its own, unless --security or --discovery says).
constexpr std::size_t kStaticUpTo = 20;

int launch(runtime::MonitorOptions& o, bool discovery_given, bool fork_agents) {
  util::huge_pages_for_children();  // first: no thread of ours exists yet
  scenario::Scenario s;
  bool auto_server = false;
  std::vector<int> id_locks;  ///< static discovery: the claimed chunks of ids (closed at exit)
  struct CloseAll {
    std::vector<int>& fds;
    ~CloseAll() {
      for (int fd : fds) ::close(fd);
    }
  } close_locks{id_locks};
  try {  // refuse a bad scenario before anything starts
    s = scenario::load_scenario(o.scenario);
    scenario::plan_formation(s);
    protocol::lockstep_batch(protocol::SampleCodec(s), s.record_every, o.batch);  // as every agent will
    // By default static discovery (from the topology: each agent meets only its leader, its
    // followers, the monitor and the launcher, by unicast) up to kStaticUpTo UAVs and with
    // security at any size; a Discovery Server of our own above that. Measured on a quiet
    // machine (BENCHMARKS.md, issue 12): paper 0.7 s static against 1.7 s through a server,
    // tree15 2.2 - 2.7 s against 3.5 s, but tree50 12.2 - 12.5 s against 10.4 s and tree100
    // 44 - 52 s against 26.8 s (the monitor and the launcher meet all N peers directly, and
    // every agent learns all of their endpoints). Simple discovery is O(N^2) (18 s for 50 UAVs).
    using transport::Discovery;
    if (!discovery_given && o.dds.discovery_server.empty() && o.dds.security_dir.empty() && o.dds.hosts.empty() &&
        s.formation.size() > kStaticUpTo)
      o.dds.discovery = Discovery::kServer;
    if (o.dds.discovery_server == "none") {  // the old spelling of --discovery simple
      if (discovery_given && o.dds.discovery != Discovery::kSimple)
        throw std::invalid_argument("--discovery-server none means --discovery simple");
      o.dds.discovery = Discovery::kSimple;
      o.dds.discovery_server.clear();
    } else if (!o.dds.discovery_server.empty()) {
      if (discovery_given && o.dds.discovery != Discovery::kServer)
        throw std::invalid_argument("--discovery " + transport::to_string(o.dds.discovery) +
                                    " and --discovery-server exclude each other");
      o.dds.discovery = Discovery::kServer;
      if (o.dds.discovery_server == "auto") {
        auto_server = true;
        o.dds.discovery_server.clear();
      }
    } else if (o.dds.discovery == Discovery::kServer) {
      auto_server = true;
    }
    cli::finish_monitor_options(o);
    // Ours, inherited by everything we start (Discovery Server, fork server, monitor, agents).
    const runtime::Scheduling sched = runtime::apply_rt_priority(o.rt_priority);
    if (!sched.refused.empty())
      std::cerr << "note: " << sched.refused
                << ": normal scheduling, where a wake-up waits for the running task's slice: "
                   "lockstep runs take longer, realtime lags more (--rt-priority off silences this)\n";
    if (o.dds.discovery == Discovery::kStatic) {
      o.dds.id_base = claim_id_base(o.dds.domain, static_cast<int>(s.formation.size()) + 2, id_locks);
      warn_if_ephemeral(o.dds.domain, o.dds.id_base, static_cast<int>(s.formation.size()) + 2);
      transport::for_participant(o.dds, s.formation, "launcher");  // every port fits
    }
    if (!o.dds.security_dir.empty()) {  // every identity checked before anything starts
      security::check(security::files(o.dds.security_dir, "launcher"));
      security::check(security::files(o.dds.security_dir, "monitor"));
      for (topology::UavIndex i = 0; i < s.formation.size(); ++i)
        security::check(security::files(
            o.dds.security_dir, security::uav_identity(s.formation.uav(i).id)));
    }
  } catch (const std::exception& e) {
    print_error(e);
    return 2;
  }
  if (o.dds.run == fs::path(o.scenario).stem().string())  // no --run given: a unique one
    o.dds.run = s.name + "-" + std::to_string(::getpid()) + "-" +
                std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                   std::chrono::system_clock::now().time_since_epoch())
                                   .count() % 1000000);
  if (o.out.empty()) o.out = "out/" + s.name;
  const std::string dir = o.out;
  const fs::path logs = fs::path(dir) / "logs";
  std::error_code ec;
  fs::create_directories(logs, ec);
  if (ec) {
    std::cerr << "error: cannot create " << logs.string() << ": " << ec.message() << '\n';
    return 2;
  }
  const fs::path bin = fs::read_symlink("/proc/self/exe", ec).parent_path();
  const std::string agent = (bin / "wingman-agent").string(), monitor = (bin / "wingman-monitor").string();
  for (const auto& p : {agent, monitor})
    if (::access(p.c_str(), X_OK) != 0) {
      std::cerr << "error: " << p << " not found (build it: ./build.sh build)\n";
      return 2;
    }

  std::unique_ptr<LocalDiscoveryServer> server;
  std::unique_ptr<transport::Dds> dds;
  transport::dds::DataWriter* stop = nullptr;
  try {
    if (auto_server) {
      server = std::make_unique<LocalDiscoveryServer>(logs / "discovery-server.log");
      o.dds.discovery_server = server->address();
    }
    transport::DdsOptions mine = o.dds;
    mine.participant_id = o.dds.id_base;
    mine.identity = "launcher";
    dds = std::make_unique<transport::Dds>(transport::for_participant(mine, s.formation, "launcher"),
                                        "wingman-run");
    stop = dds->control_writer();
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 2;
  }

  std::signal(SIGINT, on_signal);
  std::signal(SIGTERM, on_signal);
  std::map<int, Child> children;
  std::vector<int> order;  ///< pids in the order they were started
  std::unique_ptr<util::ForkServer> forks;
  int monitor_pid = -1;
  auto stop_all = [&](int sig) {
    for (auto& [pid, c] : children)
      if (c.running) ::kill(pid, sig);
  };
  std::string failure;
  try {
    auto args = runtime::common_args(o, o.scenario);
    std::vector<std::string> margs = {monitor};
    margs.insert(margs.end(), args.begin(), args.end());
    // Distinct RTPS participant ids: 0 the launcher, 1 the monitor, 2... the agents (no probing
    // for free ports at start-up).
    int next_id = o.dds.id_base + 1;
    margs.insert(margs.end(), {"--out", dir, "--participant-id", std::to_string(next_id++)});
    if (o.plain) margs.push_back("--plain");
    for (const auto& a : runtime::http_args(o)) margs.push_back(a);
    monitor_pid = util::spawn(margs, "");
    children[monitor_pid] = Child{"monitor", "", true, false, 0, {}, false};
    order.push_back(monitor_pid);
    // The agents, forked from one wingman-agent that was linked and initialised once (about
    // 40 ms of CPU per agent less, util/fork_server.h), unless --spawn exec.
    if (fork_agents) {
      const std::string log = (logs / "fork-server.log").string();
      fs::remove(log, ec);
      forks = std::make_unique<util::ForkServer>(std::vector<std::string>{agent, "--preload", o.scenario}, log);
      children[forks->pid()] = Child{"fork-server", log, true, false, 0, {}, false};
      order.push_back(forks->pid());
    }
    for (topology::UavIndex i : s.formation.topological_order()) {
      if (g_interrupt) break;  // Ctrl-C while starting: start no more
      const std::string id = s.formation.uav(i).id;
      std::vector<std::string> aargs = {agent};
      aargs.insert(aargs.end(), args.begin(), args.end());
      aargs.insert(aargs.end(), {"--uav", id});
      aargs.insert(aargs.end(), {"--participant-id", std::to_string(next_id++)});
      const std::string log = (logs / (id + ".log")).string();
      fs::remove(log, ec);
      const int pid = forks ? forks->spawn(aargs, log) : util::spawn(aargs, log);
      children[pid] = Child{id, log, true, false, 0, {}};
      order.push_back(pid);
    }
    if (forks) forks->close();  // it exits once its last child is up
  } catch (const std::exception& e) {
    if (forks) forks->close();
    failure = e.what();
    std::cerr << "error: " << failure << '\n';
    transport::publish_control(stop, msg::RUN_STOP, failure);
  }

  // Until the monitor ends: reap, report a dead agent once, forward interrupts.
  const auto deadline = Clock_t::now() + o.start_timeout + std::chrono::hours(1);
  bool forwarded = false, monitor_running = monitor_pid > 0;
  int monitor_status = 0;
  while (monitor_running) {
    if (g_interrupt && !forwarded) {
      stop_all(SIGINT);
      forwarded = true;
    }
    // --http-keep: the monitor serves after the run until interrupted; no deadline then.
    if (!o.http_keep && Clock_t::now() > deadline && failure.empty()) {
      failure = "the run did not end within its deadline";
      std::cerr << "error: " << failure << '\n';
      stop_all(SIGTERM);
    }
    int st = 0;
    rusage ru{};
    const int pid = ::wait4(-1, &st, WNOHANG, &ru);
    if (pid <= 0) {
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    if (server && pid == server->pid()) {
      server->reaped();
      if (failure.empty() && !g_interrupt) {
        failure = "the discovery server " + util::describe_exit(st) + " (log: " +
                  (logs / "discovery-server.log").string() + ")";
        std::cerr << "error: " << failure << '\n';
        transport::publish_control(stop, msg::RUN_STOP, failure);
      }
      continue;
    }
    auto it = children.find(pid);
    if (it == children.end()) continue;
    it->second.running = false;
    it->second.status = st;
    it->second.usage = ru;
    if (pid == monitor_pid) {
      monitor_running = false;
      monitor_status = st;
      continue;
    }
    if (!it->second.uav) continue;  // the fork server: ends once every agent is started
    if (!agent_ended_well(st) && failure.empty() && !g_interrupt) {
      // An agent that died is lost to the formation, not the end of the run: its followers fly
      // on (failover, see sim/links.h); a failure it reported (FAILED) still ends the run at
      // the monitor. The monitor counts it as an unplanned loss (exit code 3).
      const std::string why = "agent " + util::describe_exit(st);
      std::cerr << "warning: UAV " << it->second.name << ": " << why << " (log: " << it->second.log
                << "); the formation flies on without it\n";
      transport::publish_control(stop, msg::RUN_LOST, why, it->second.name);
      it->second.reported = true;
    }
  }

  // Then the agents: they end on their own (done, or STOP); then TERM, then KILL.
  auto reap_for = [&](std::chrono::milliseconds d) {
    const auto until = Clock_t::now() + d;
    for (;;) {
      bool any = false;
      for (auto& [pid, c] : children) {
        if (!c.running) continue;
        int st = 0;
        rusage ru{};
        if (::wait4(pid, &st, WNOHANG, &ru) == pid) {
          c.running = false;
          c.status = st;
          c.usage = ru;
        } else {
          any = true;
        }
      }
      if (!any || Clock_t::now() > until) return !any;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  };
  // A monitor that failed has sent STOP, but agents still starting may not have matched it
  // yet: say it again at once (they leave with exit code 3), instead of waiting 10 s for them.
  if (monitor_pid > 0 && !(WIFEXITED(monitor_status) && WEXITSTATUS(monitor_status) != 2))
    transport::publish_control(stop, msg::RUN_STOP, "the monitor failed");
  if (!reap_for(std::chrono::seconds(10))) {
    transport::publish_control(stop, msg::RUN_STOP, "the monitor has ended");
    stop_all(SIGTERM);
    if (!reap_for(std::chrono::seconds(3))) {
      stop_all(SIGKILL);
      reap_for(std::chrono::seconds(5));
    }
  }
  try {
    write_processes_csv(fs::path(dir) / "processes.csv", children, order);
  } catch (const std::exception& e) {
    std::cerr << "warning: " << e.what() << '\n';
  }
  dds.reset();  // leave the domain before its discovery server goes
  if (server) server->stop();
  for (const auto& [pid, c] : children)
    if (c.uav && !agent_ended_well(c.status) &&
        failure.empty() && !g_interrupt && !c.reported)
      std::cerr << "warning: UAV " << c.name << ": agent " << util::describe_exit(c.status)
                << " (log: " << c.log << ")\n";
  if (monitor_pid <= 0) return 2;
  if (!WIFEXITED(monitor_status)) {
    std::cerr << "error: the monitor " << util::describe_exit(monitor_status) << '\n';
    return 2;
  }
  return WEXITSTATUS(monitor_status);
}

}  // namespace

void add_run_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<runtime::MonitorOptions>();
  auto* run = app.add_subcommand(
      "run", "Run the formation distributed: one wingman-agent process per UAV and a monitor");
  run->add_option("SCENARIO", o->scenario, "scenario file (YAML)")->required();
  run->add_option("--out", o->out, "output folder: records and logs/ (default out/<scenario>)");
  run->add_option("--domain", o->dds.domain, "DDS domain id (0..232)")->capture_default_str();
  run->add_option("--run", o->dds.run, "run id, the DDS partition (default: unique)");
  run->add_option_function<std::string>(
         "--clock",
         [o](const std::string& v) {
           o->clock = v == "realtime" ? transport::Clock::kRealtime : transport::Clock::kLockstep;
         },
         "lockstep (default: deterministic) or realtime")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  run->add_option("--rate", o->rate, "realtime: sim seconds per wall second")
      ->check(CLI::PositiveNumber)->capture_default_str();
  run->add_option("--publish-rate", o->publish_rate, "realtime: messages per wall second of each agent [Hz]")
      ->check(CLI::Range(1.0, 10000.0))->capture_default_str();
  run->add_option("--playout", o->playout_ms,
                  "realtime: a jitter buffer: fly on each leader's trajectory delayed by at least this "
                  "[ms of wall time], more while its samples come later; 0: its newest sample as soon "
                  "as it arrives; default: four publish periods")
      ->check(CLI::Range(0.0, 60000.0));
  run->add_option("--batch", o->batch, "lockstep: steps per DDS message (default 0: as many as one message holds, e.g. "
      "1462 for the Silver Fox recorded every 10 steps)")
      ->check(CLI::Range(std::size_t{0}, protocol::kMaxValues))->capture_default_str();
  run->add_option("--transport", o->dds.transport, "udp (default: UDPv4 only) or shm (Fast DDS built-in: shared memory between processes on one host, UDP otherwise)")
      ->check(CLI::IsMember({"udp", "shm"}))->capture_default_str();
  auto discovery_given = std::make_shared<bool>(false);
  o->dds.discovery = transport::Discovery::kStatic;
  run->add_option_function<std::string>(
         "--discovery",
         [o, discovery_given](const std::string& v) {
           *discovery_given = true;
           o->dds.discovery = v == "simple"   ? transport::Discovery::kSimple
                              : v == "server" ? transport::Discovery::kServer
                                              : transport::Discovery::kStatic;
         },
         "static (default up to 20 UAVs and with --security: every process meets by unicast only "
         "the participants the topology says it must), simple (SPDP over multicast, every one meets every other) or server "
         "(a Fast DDS Discovery Server: --discovery-server, default auto; the default above 20 "
         "UAVs)")
      ->check(CLI::IsMember({"static", "simple", "server"}));
  run->add_option("--discovery-server", o->dds.discovery_server,
                  "auto: start a Fast DDS Discovery Server for this run on 127.0.0.1; HOST:PORT: "
                  "use that server (id 0); none: the same as --discovery simple");
  run->add_option_function<int>(
         "--stall-timeout", [o](int v) { o->stall_timeout = std::chrono::seconds(v); },
         "fail after this many seconds without progress (default 30)")
      ->check(CLI::Range(1, 86400));
  run->add_option_function<int>(
         "--start-timeout", [o](int v) { o->start_timeout = std::chrono::seconds(v); },
         "fail when not every agent is ready after this many seconds (default 120)")
      ->check(CLI::Range(1, 86400));
  run->add_option("--security", o->dds.security_dir,
                  "DDS-Security folder (wingman security init): every process authenticates with "
                  "its own identity; works with --discovery static (default) and simple, not server")
      ->check(CLI::ExistingDirectory);
  run->add_option("--log-level", o->log_level, "agents' log level (trace..off)");
  cli::add_rt_priority_option(*run, o->rt_priority);
  run->add_flag("--plain", o->plain, "plain progress lines even on a terminal");
  cli::add_http_options(*run, *o);
  auto spawn = std::make_shared<std::string>("fork");
  run->add_option("--spawn", *spawn,
                  "fork (default: the agents are forked from one wingman-agent that was started, "
                  "linked and initialised once) or exec (each agent exec'd on its own)")
      ->check(CLI::IsMember({"fork", "exec"}))->capture_default_str();
  auto plots = std::make_shared<bool>(false);
  run->add_flag("--plots", *plots, "also write figures (wingman plot) in OUT/plots");
  run->callback([o, plots, discovery_given, spawn, &exit_code] {
    exit_code = launch(*o, *discovery_given, *spawn == "fork");
    if (*plots && (exit_code == 0 || exit_code == 1)) {
      const std::string dir = o->out;
      try {
        std::cout << "wrote " << make_plots(dir).size() << " figures in " << dir << "/plots\n";
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
        exit_code = 2;
      }
    }
  });
}

}  // namespace wingman::cli
