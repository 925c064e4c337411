#include "wingman/launcher/launcher.h"

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <memory>

#include "discovery_server.h"
#include "participant_ids.h"
#include "processes.h"
#include "wingman/protocol/codec.h"
#include "wingman/protocol/topics.h"
#include "wingman/runtime/process.h"
#include "wingman/scenario/scenario.h"
#include "wingman/security/security.h"
#include "wingman/transport/participant.h"
#include "wingman/util/fork_server.h"
#include "wingman/util/process.h"

namespace wingman::launcher {
namespace fs = std::filesystem;
using Clock_t = std::chrono::steady_clock;
using runtime::Exit;
using transport::Discovery;

namespace {

volatile std::sig_atomic_t g_interrupt = 0;
void on_signal(int) { g_interrupt = 1; }

/// How often the launcher looks at its children while it waits for them, at the longest: a child
/// that ends cuts the nap short (nap).
constexpr std::chrono::milliseconds kReapPoll{20};

/// SIGCHLD's handler: none needed, only its interruption of nap (nanosleep and poll end with
/// EINTR after a handler, SA_RESTART or not; reads and writes restart). Fast DDS's threads
/// block the signal (join), so it always interrupts the main thread.
void on_child(int) {}

/// Sleeps `d`, or until a signal arrives (a child ended, Ctrl-C): the end of a run is seen when
/// it happens, not up to kReapPoll later (std::this_thread::sleep_for resumes after a signal).
void nap(std::chrono::milliseconds d) {
  const timespec ts{static_cast<time_t>(d.count() / 1000), static_cast<long>(d.count() % 1000) * 1'000'000L};
  ::nanosleep(&ts, nullptr);
}
/// Realtime: how many times a monitor that dies is replaced (docs/distributed.md#a-monitor-that-dies).
/// Each replacement's GUID prefix is chosen before the agents start, so that they obey its
/// control messages (--control-from).
constexpr std::size_t kMonitorReplacements = 3;

/// One "error: ..." line per problem (a TopologyError carries several, each with its place).
void print_error(const std::exception& e) {
  if (const auto* t = dynamic_cast<const topology::TopologyError*>(&e)) {
    for (const auto& p : t->problems()) std::cerr << "error: " << p.to_string() << '\n';
    return;
  }
  std::cerr << "error: " << e.what() << '\n';
}

/// One launch, phase by phase: prepare (everything checked before anything starts), folders,
/// join (the launcher's own participant, and the Discovery Server of the run), start (monitor,
/// fork server, agents), supervise (until the monitor ends), tear down (the agents, the records
/// of the processes, the domain).
class Launch {
 public:
  explicit Launch(LaunchOptions& o) : o_(o) {}
  ~Launch() {
    for (int fd : id_locks_) ::close(fd);
  }
  Launch(const Launch&) = delete;
  Launch& operator=(const Launch&) = delete;

  int run() {
    util::huge_pages_for_children();  // first: no thread of ours exists yet
    struct sigaction child{};
    child.sa_handler = on_child;
    child.sa_flags = SA_RESTART;  // reads and writes go on; sleeps and polls end (EINTR)
    ::sigemptyset(&child.sa_mask);
    ::sigaction(SIGCHLD, &child, nullptr);
    try {
      prepare();
    } catch (const std::exception& e) {
      print_error(e);
      return runtime::code(Exit::kFailed);
    }
    if (!make_folders() || !start_fork_server()) return runtime::code(Exit::kFailed);
    if (!join()) {
      if (forks_) forks_->close();  // it leaves once its requests close: nothing was started
      if (!reap_for(std::chrono::seconds(5))) {
        signal_all(SIGKILL);
        reap_for(std::chrono::seconds(5));
      }
      return runtime::code(Exit::kFailed);
    }
    std::signal(SIGINT, on_signal);
    std::signal(SIGTERM, on_signal);
    start();
    supervise();
    return tear_down();
  }

 private:
  /// The scenario loads and plans, the options combine, discovery is chosen, the participant ids
  /// are claimed and every identity checks: a bad run is refused before anything starts.
  void prepare() {
    s_ = scenario::load_scenario(o_.scenario);
    if (!o_.start_timeout_given) o_.start_timeout = runtime::default_start_timeout(s_.formation.size());
    scenario::plan_formation(s_);
    protocol::lockstep_batch(protocol::SampleCodec(s_), s_.record_every, o_.batch);  // as every agent will
    choose_discovery();
    runtime::finish_options(o_);
    // Ours, inherited by everything we start (Discovery Server, fork server, monitor, agents).
    const runtime::Scheduling sched = runtime::apply_rt_priority(o_.rt_priority, o_.clock == transport::Clock::kRealtime);
    if (!sched.refused.empty())
      std::cerr << "note: " << sched.refused
                << ": normal scheduling, where a wake-up waits for the running task's slice: "
                   "lockstep runs take longer, realtime lags more (--rt-priority off silences this)\n";
    const int participants = static_cast<int>(s_.formation.size()) + 2;
    if (o_.dds.discovery == Discovery::kStatic) {
      o_.dds.id_base = claim_id_base(o_.dds.domain, participants, id_locks_);
      warn_if_ephemeral(o_.dds.domain, o_.dds.id_base, participants);
      transport::for_participant(o_.dds, s_.formation, "launcher");  // every port fits
    }
    if (!o_.dds.security_dir.empty()) {  // every identity checked before anything starts
      security::check_formation(o_.dds.security_dir, s_.formation);
      security::check(security::files(o_.dds.security_dir, "launcher"));
      security::check(security::files(o_.dds.security_dir, "monitor"));
      for (const auto& u : s_.formation.uavs())
        security::check(security::files(o_.dds.security_dir, security::uav_identity(u.id)));
    }
  }

  /// Static discovery (each agent meets only its leader, its followers, the monitor and the
  /// launcher, by unicast) up to kStaticUpTo UAVs and with security at any size; a Discovery
  /// Server of our own above that, where the monitor and the launcher meeting all N peers
  /// directly costs more than the relay (docs/performance.md#discovery-static-or-server).
  void choose_discovery() {
    auto& d = o_.dds;
    if (!o_.discovery_given && d.discovery_server.empty() && d.security_dir.empty() &&
        d.hosts.empty() && s_.formation.size() > kStaticUpTo)
      d.discovery = Discovery::kServer;
    if (d.discovery_server == "none") {  // --discovery simple by another name
      if (o_.discovery_given && d.discovery != Discovery::kSimple)
        throw std::invalid_argument("--discovery-server none means --discovery simple");
      d.discovery = Discovery::kSimple;
      d.discovery_server.clear();
    } else if (!d.discovery_server.empty()) {
      if (o_.discovery_given && d.discovery != Discovery::kServer)
        throw std::invalid_argument("--discovery " + transport::to_string(d.discovery) +
                                    " and --discovery-server exclude each other");
      d.discovery = Discovery::kServer;
      if (d.discovery_server == "auto") {
        auto_server_ = true;
        d.discovery_server.clear();
      }
    } else if (d.discovery == Discovery::kServer) {
      auto_server_ = true;
    }
  }

  /// The run id (unique unless --run), the output and log folders, the two programs.
  bool make_folders() {
    if (o_.dds.run == fs::path(o_.scenario).stem().string())  // no --run given: a unique one
      o_.dds.run = s_.name + "-" + std::to_string(::getpid()) + "-" +
                   std::to_string(std::chrono::duration_cast<std::chrono::milliseconds>(
                                      std::chrono::system_clock::now().time_since_epoch())
                                      .count() % 1000000);
    if (o_.out.empty()) o_.out = "out/" + s_.name;
    logs_ = fs::path(o_.out) / "logs";
    std::error_code ec;
    fs::create_directories(logs_, ec);
    if (ec) {
      std::cerr << "error: cannot create " << logs_.string() << ": " << ec.message() << '\n';
      return false;
    }
    const fs::path bin = fs::read_symlink("/proc/self/exe", ec).parent_path();
    agent_ = (bin / "wingman-agent").string();
    monitor_ = (bin / "wingman-monitor").string();
    for (const auto& p : {agent_, monitor_})
      if (::access(p.c_str(), X_OK) != 0) {
        std::cerr << "error: " << p << " not found (build it: ./build.sh build)\n";
        return false;
      }
    return true;
  }

  /// The fork server (docs/performance.md#fork-server), unless --spawn exec: started before the
  /// launcher joins the domain, so that its exec, linking and pre-loading of the scenario overlap
  /// the Discovery Server's and the launcher's own DDS start (it needs nothing from either:
  /// every agent's arguments come with its request). Whether it started.
  bool start_fork_server() {
    if (!o_.fork_agents) return true;
    try {
      const std::string log = (logs_ / "fork-server.log").string();
      std::error_code ec;
      fs::remove(log, ec);
      forks_ = std::make_unique<util::ForkServer>(std::vector<std::string>{agent_, "--preload", o_.scenario}, log);
      add_child(forks_->pid(), Child{"fork-server", log, true, false, 0, {}, false});
      return true;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << '\n';
      return false;
    }
  }

  /// The run's Discovery Server (when it has its own) and the launcher's participant, whose
  /// control writer carries STOP and RUN_LOST.
  bool join() {
    try {
      if (auto_server_) {
        server_ = std::make_unique<LocalDiscoveryServer>(logs_ / "discovery-server.log");
        o_.dds.discovery_server = server_->address();
      }
      transport::DdsOptions mine = o_.dds;
      mine.participant_id = o_.dds.id_base;
      mine.identity = "launcher";
      // Fast DDS's threads, created here, inherit a mask that blocks SIGCHLD (see nap).
      sigset_t chld, before;
      ::sigemptyset(&chld);
      ::sigaddset(&chld, SIGCHLD);
      ::pthread_sigmask(SIG_BLOCK, &chld, &before);
      try {
        dds_ = std::make_unique<transport::Dds>(
            transport::for_participant(mine, s_.formation, "launcher"), "wingman-run");
        control_ = dds_->control_writer();
      } catch (...) {
        ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
        throw;
      }
      ::pthread_sigmask(SIG_SETMASK, &before, nullptr);
      // Control only from the run (docs/security.md#control-only-from-the-run): every agent and
      // the monitor obey wingman/control from this participant and the monitor only, known by
      // their GUID prefixes: ours, and one we give the monitor. With security the permissions
      // already say who may write control (and the prefix derives from the certificate).
      if (o_.dds.security_dir.empty()) {
        const std::string own = dds_->guid_prefix();
        const transport::GuidPrefix own_prefix = transport::parse_guid_prefix(own, "the launcher's GUID prefix");
        // A monitor's prefix: random where Fast DDS puts the process, so each one differs.
        const auto monitor_prefix = [&] {
          return transport::format_guid_prefix(transport::launch_guid_prefix(own_prefix, o_.dds.id_base + 1));
        };
        monitor_prefix_ = monitor_prefix();
        o_.dds.control_from = {own, monitor_prefix_};
        for (std::size_t r = 0; r < kMonitorReplacements; ++r) {
          successors_.push_back(monitor_prefix());
          o_.dds.control_from.push_back(successors_.back());
        }
      }
      return true;
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << '\n';
      return false;
    }
  }

  /// The monitor, then the agents in topological order (forked from one pre-loaded
  /// wingman-agent, docs/performance.md#fork-server, unless --spawn exec). Participant ids: the
  /// launcher's numbering (transport::default_participant_id), so no process probes for free
  /// ports.
  void start() {
    try {
      const auto args = runtime::common_args(o_, o_.scenario);
      int next_id = o_.dds.id_base + 1;
      std::vector<std::string> margs = {monitor_};
      margs.insert(margs.end(), args.begin(), args.end());
      margs.insert(margs.end(), {"--out", o_.out, "--participant-id", std::to_string(next_id++)});
      if (!monitor_prefix_.empty()) margs.insert(margs.end(), {"--guid-prefix", monitor_prefix_});
      if (o_.plain) margs.push_back("--plain");
      for (const auto& a : runtime::http_args(o_)) margs.push_back(a);
      monitor_args_ = margs;
      write_attach_script(args);
      monitor_pid_ = util::spawn(margs, "");
      add_child(monitor_pid_, Child{"monitor", "", true, false, 0, {}, false});
      std::error_code ec;
      for (topology::UavIndex i : s_.formation.topological_order()) {
        if (g_interrupt) break;  // Ctrl-C while starting: start no more
        const std::string id = s_.formation.uav(i).id;
        std::vector<std::string> aargs = {agent_};
        aargs.insert(aargs.end(), args.begin(), args.end());
        aargs.insert(aargs.end(), {"--uav", id, "--participant-id", std::to_string(next_id++)});
        const std::string log = (logs_ / (id + ".log")).string();
        fs::remove(log, ec);
        const int pid = forks_ ? forks_->spawn(aargs, log) : util::spawn(aargs, log);
        add_child(pid, Child{id, log, true, false, 0, {}});
      }
      if (forks_) forks_->close();  // it exits once its last child is up
    } catch (const std::exception& e) {
      if (forks_) forks_->close();
      fail(e.what());
    }
  }

  /// Until the monitor ends: reap, report a dead agent once (RUN_LOST: the formation flies on
  /// without it), forward interrupts, end a run that passes its deadline.
  void supervise() {
    const auto deadline = Clock_t::now() + o_.start_timeout + std::chrono::hours(1);
    bool forwarded = false, monitor_running = monitor_pid_ > 0;
    while (monitor_running) {
      if (g_interrupt && !forwarded) {
        signal_all(SIGINT);
        forwarded = true;
      }
      // --http-keep: the monitor serves after the run until interrupted; no deadline then.
      if (!o_.http_keep && Clock_t::now() > deadline && failure_.empty()) {
        failure_ = "the run did not end within its deadline";
        std::cerr << "error: " << failure_ << '\n';
        signal_all(SIGTERM);
      }
      int st = 0;
      rusage ru{};
      const int pid = ::wait4(-1, &st, WNOHANG, &ru);
      if (pid <= 0) {
        nap(kReapPoll);
        continue;
      }
      if (server_ && pid == server_->pid()) {
        server_->reaped(st, ru);
        if (failure_.empty() && !g_interrupt)
          fail("the discovery server " + util::describe_exit(st) + " (log: " +
               (logs_ / "discovery-server.log").string() + ")");
        continue;
      }
      auto it = children_.find(pid);
      if (it == children_.end()) continue;
      Child& c = it->second;
      c.running = false;
      c.status = st;
      c.usage = ru;
      if (pid == monitor_pid_ && replace_monitor(st)) continue;
      if (pid == monitor_pid_) {
        monitor_running = false;
        monitor_status_ = st;
        continue;
      }
      if (!c.uav) continue;  // the fork server: ends once every agent is started
      if (!agent_ended_well(st) && failure_.empty() && !g_interrupt) {
        // An agent that died is lost to the formation, not the end of the run: its followers
        // fly on (failover, reference/); a failure it reported (FAILED) still ends the run at
        // the monitor, which counts this one as an unplanned loss.
        const std::string why = "agent " + util::describe_exit(st);
        std::cerr << "warning: UAV " << c.name << ": " << why << " (log: " << c.log
                  << "); the formation flies on without it\n";
        transport::publish_control(control_, msg::RUN_LOST, why, c.name);
        c.reported = true;
      }
    }
  }

  /// OUT/attach.sh: the command that attaches a read-only monitor to this run (the run's options
  /// that say where and how it flies, --attach RUN; docs/distributed.md#attaching-a-monitor).
  void write_attach_script(std::vector<std::string> args) const {
    for (const char* own : {"--run", "--control-from", "--scenario"}) {
      const auto at = std::find(args.begin(), args.end(), own);
      if (at != args.end()) args.erase(at, at + 2);
    }
    std::string line = "exec '" + monitor_ + "' --scenario '" + fs::absolute(o_.scenario).string() + "'";
    for (const auto& a : args) line += " '" + a + "'";
    util::write_file_atomic((fs::path(o_.out) / "attach.sh").string(),
                            "#!/bin/sh\n# A read-only monitor of run " + o_.dds.run +
                                " while it flies; Ctrl-C leaves (docs/distributed.md#attaching-a-monitor).\n" +
                                "# More options: sh attach.sh --http 8080, --out DIR (records from the step it joins).\n" +
                                line + " --attach '" + o_.dds.run + "' \"$@\"\n");
  }

  /// Whether the monitor had begun its records (a row past the header of
  /// OUT/trajectory.csv.partial): the run has started, and there is something to take over.
  bool recording() const {
    std::ifstream in(fs::path(o_.out) / "trajectory.csv.partial");
    std::string header, row;
    return std::getline(in, header) && std::getline(in, row);
  }

  /// Realtime, once its records have begun: a monitor killed (not one that ended with its verdict) is replaced
  /// by one that attaches and takes over the records (wingman-monitor --attach RUN --take-over),
  /// while the formation flies on; the agents are told (RUN_LOST of "monitor"), so that they wait
  /// no acknowledgment of the dead one at the end. Returns whether it was replaced.
  bool replace_monitor(int status) {
    if (o_.clock != transport::Clock::kRealtime || !WIFSIGNALED(status) || !failure_.empty() || g_interrupt ||
        replaced_ >= kMonitorReplacements || !recording())
      return false;
    const std::string why = "the monitor " + util::describe_exit(status);
    std::cerr << "warning: " << why << "; the formation flies on, and another monitor takes over the "
              << "records (those until it joins are missing)\n";
    transport::publish_control(control_, msg::RUN_LOST, why, protocol::kMonitorReader);
    std::vector<std::string> args = monitor_args_;
    const auto prefix = std::find(args.begin(), args.end(), "--guid-prefix");
    if (prefix != args.end()) *(prefix + 1) = successors_[replaced_];
    const auto run = std::find(args.begin(), args.end(), "--run");
    args.erase(run, run + 2);  // --attach names it
    args.insert(args.end(), {"--attach", o_.dds.run, "--take-over"});
    ++replaced_;
    try {
      monitor_pid_ = util::spawn(args, "");
    } catch (const std::exception& e) {
      fail(e.what());
      return false;
    }
    add_child(monitor_pid_, Child{"monitor", "", true, false, 0, {}, false});
    return true;
  }

  /// The agents end on their own (done, or STOP), else TERM, then KILL; processes.csv; the
  /// launcher leaves the domain before its Discovery Server goes. Returns the exit code.
  int tear_down() {
    // A monitor that failed has sent STOP, but agents still starting may not have matched it
    // yet: say it again at once (they leave with kStopped), instead of waiting 10 s for them.
    if (monitor_pid_ > 0 && !(WIFEXITED(monitor_status_) &&
                              WEXITSTATUS(monitor_status_) != runtime::code(Exit::kFailed)))
      transport::publish_control(control_, msg::RUN_STOP, "the monitor failed");
    if (!reap_for(std::chrono::seconds(10))) {
      transport::publish_control(control_, msg::RUN_STOP, "the monitor has ended");
      signal_all(SIGTERM);
      if (!reap_for(std::chrono::seconds(3))) {
        signal_all(SIGKILL);
        reap_for(std::chrono::seconds(5));
      }
    }
    dds_.reset();  // leave the domain before its discovery server goes
    if (server_) {
      server_->stop();
      // Its row (first: it started first), keyed apart from every pid: what relaying the
      // formation's discovery cost.
      children_[-1] = Child{"discovery-server", (logs_ / "discovery-server.log").string(), false, false,
                            server_->status(), server_->usage(), false};
      order_.insert(order_.begin(), -1);
    }
    try {
      write_processes_csv(fs::path(o_.out) / "processes.csv", children_, order_);
    } catch (const std::exception& e) {
      std::cerr << "warning: " << e.what() << '\n';
    }
    for (const auto& [pid, c] : children_)
      if (c.uav && !agent_ended_well(c.status) && failure_.empty() && !g_interrupt && !c.reported)
        std::cerr << "warning: UAV " << c.name << ": agent " << util::describe_exit(c.status)
                  << " (log: " << c.log << ")\n";
    if (monitor_pid_ <= 0) return runtime::code(Exit::kFailed);
    if (!WIFEXITED(monitor_status_)) {
      std::cerr << "error: the monitor " << util::describe_exit(monitor_status_) << '\n';
      return runtime::code(Exit::kFailed);
    }
    return WEXITSTATUS(monitor_status_);
  }

  /// Reaps what ends within `d`; whether every child has ended.
  bool reap_for(std::chrono::milliseconds d) {
    const auto until = Clock_t::now() + d;
    for (;;) {
      bool any = false;
      for (auto& [pid, c] : children_) {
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
      nap(kReapPoll);
    }
  }

  void add_child(int pid, Child c) {
    children_[pid] = std::move(c);
    order_.push_back(pid);
  }
  void signal_all(int sig) {
    for (auto& [pid, c] : children_)
      if (c.running) ::kill(pid, sig);
  }
  /// The run cannot go on: says why and tells every process to STOP.
  void fail(const std::string& why) {
    failure_ = why;
    std::cerr << "error: " << why << '\n';
    transport::publish_control(control_, msg::RUN_STOP, why);
  }

  LaunchOptions& o_;
  scenario::Scenario s_;
  bool auto_server_ = false;
  std::vector<int> id_locks_;  ///< static discovery: the claimed chunks of ids
  fs::path logs_;
  std::string agent_, monitor_;  ///< the programs
  std::string monitor_prefix_;   ///< the GUID prefix we give the monitor (empty with security)
  std::vector<std::string> successors_;  ///< those of its replacements (empty with security)
  std::vector<std::string> monitor_args_;  ///< the monitor's command line
  std::size_t replaced_ = 0;     ///< monitors replaced so far
  std::unique_ptr<LocalDiscoveryServer> server_;
  std::unique_ptr<transport::Dds> dds_;
  transport::dds::DataWriter* control_ = nullptr;
  std::map<int, Child> children_;
  std::vector<int> order_;  ///< pids in the order they were started
  std::unique_ptr<util::ForkServer> forks_;
  int monitor_pid_ = -1;
  int monitor_status_ = 0;
  std::string failure_;
};

}  // namespace

int launch(LaunchOptions& o) { return Launch(o).run(); }

}  // namespace wingman::launcher
