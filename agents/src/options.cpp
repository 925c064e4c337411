#include "wingman/agents/options.h"

#include <spdlog/cfg/env.h>
#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <filesystem>

#include "wingman/util/process.h"
#include "wingman/web/live_server.h"

namespace wingman::agents {
namespace {

int parse_rt_priority(const std::string& v) {
  if (v == "auto") return -1;
  if (v == "off") return 0;
  std::size_t end = 0;
  int p = 0;
  try {
    p = std::stoi(v, &end);
  } catch (const std::exception&) {
    end = 0;
  }
  if (end == 0 || end != v.size() || p < 1 || p > 99)
    throw std::invalid_argument("expected auto, off or a SCHED_RR priority 1..99, not '" + v + "'");
  return p;
}

}  // namespace

void add_rt_priority_option(CLI::App& app, int& target) {
  app.add_option_function<std::string>(
         "--rt-priority", [&target](const std::string& v) { target = parse_rt_priority(v); },
         "auto (default: SCHED_RR priority " + std::to_string(kDefaultRtPriority) +
             " when permitted, as root or with CAP_SYS_NICE or `ulimit -r`, normal scheduling "
             "otherwise), off (normal scheduling) or 1..99 (SCHED_RR at that priority, or fail): "
             "wake-ups preempt the running task instead of waiting for its slice")
      ->check(CLI::Validator(
          [](std::string& v) -> std::string {
            try {
              parse_rt_priority(v);
              return {};
            } catch (const std::invalid_argument& e) {
              return e.what();
            }
          },
          "auto|off|1..99"));
}

Scheduling apply_rt_priority(int rt_priority) {
  if (rt_priority == 0) return {"normal (--rt-priority off)", {}};
  const int p = rt_priority < 0 ? kDefaultRtPriority : rt_priority;
  const std::string refused = util::set_round_robin(p);
  if (refused.empty()) return {"SCHED_RR priority " + std::to_string(p), {}};
  const std::string why = "SCHED_RR priority " + std::to_string(p) + " refused: " + refused +
                          " (it takes root, CAP_SYS_NICE or `ulimit -r " + std::to_string(p) + "`)";
  if (rt_priority > 0) throw std::invalid_argument("--rt-priority " + std::to_string(p) + ": " + why);
  return {"normal (" + why + ")", why};
}

void add_common_options(CLI::App& app, AgentOptions& o) {
  app.add_option("--scenario", o.scenario, "scenario file (YAML)")->required();
  app.add_option("--domain", o.dds.domain, "DDS domain id (0..232)")->capture_default_str();
  app.add_option("--run", o.dds.run, "run id: the DDS partition (default: the scenario file's stem)");
  app.add_option_function<std::string>(
         "--clock",
         [&o](const std::string& v) { o.clock = v == "realtime" ? Clock::kRealtime : Clock::kLockstep; },
         "lockstep (default: deterministic) or realtime (wall-clock paced)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
  app.add_option("--rate", o.rate, "realtime: sim seconds per wall second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--publish-rate", o.publish_rate,
                 "realtime: messages per wall second of each agent [Hz]; steps are computed in "
                 "chunks of one period")
      ->check(CLI::Range(1.0, 10000.0))
      ->capture_default_str();
  app.add_option("--playout", o.playout_ms,
                 "realtime: a jitter buffer: fly on each leader's trajectory delayed by at least this "
                 "[ms of wall time], more while its samples come later (a smooth reference instead of "
                 "a staircase of held samples); 0: its newest sample as soon as it arrives; default: "
                 "four publish periods")
      ->check(CLI::Range(0.0, 60000.0));
  app.add_option("--batch", o.batch, "lockstep: steps per DDS message (default 0: as many as one message holds, e.g. "
      "1462 for the Silver Fox recorded every 10 steps)")
      ->check(CLI::Range(std::size_t{0}, kMaxValues))
      ->capture_default_str();
  app.add_option("--transport", o.dds.transport, "udp (default: UDPv4 only) or shm (Fast DDS built-in: shared memory between processes on one host, UDP otherwise)")
      ->check(CLI::IsMember({"udp", "shm"}))
      ->capture_default_str();
  app.add_option_function<std::string>(
         "--discovery",
         [&o](const std::string& v) {
           o.dds.discovery = v == "static"   ? Discovery::kStatic
                             : v == "server" ? Discovery::kServer
                                             : Discovery::kSimple;
         },
         "simple (default: SPDP over multicast), static (unicast to the participants the topology "
         "says this one must meet, no multicast; see --hosts) or server (--discovery-server)")
      ->check(CLI::IsMember({"simple", "static", "server"}));
  app.add_option("--hosts", o.dds.hosts,
                 "static discovery: where every participant is, NAME=HOST[:ID],... (NAME a UAV, "
                 "monitor or launcher; ID its participant id, default 0 launcher, 1 monitor, 2 + k "
                 "the k-th UAV in topological order) or @FILE; default: all on 127.0.0.1");
  app.add_option("--id-base", o.dds.id_base,
                 "static discovery: added to the default participant ids (wingman run picks a "
                 "free block per run)")
      ->check(CLI::Range(0, 30000));
  app.add_option("--discovery-server", o.dds.discovery_server,
                 "HOST:PORT of a Fast DDS Discovery Server (fastdds discovery -i 0 ...); "
                 "implies --discovery server");
  app.add_option("--security", o.dds.security_dir,
                 "DDS-Security folder (wingman security init): authenticate, check permissions and "
                 "protect traffic; this process uses its own identity in it")
      ->check(CLI::ExistingDirectory);
  app.add_option("--participant-id", o.dds.participant_id,
                 "RTPS participant id (default: the first free one; with static discovery, the "
                 "host map's)")
      ->check(CLI::Range(-1, 32000));
  app.add_option_function<int>(
         "--stall-timeout", [&o](int s) { o.stall_timeout = std::chrono::seconds(s); },
         "fail after this many seconds without progress (default 30)")
      ->check(CLI::Range(1, 86400));
  app.add_option_function<int>(
         "--start-timeout", [&o](int s) { o.start_timeout = std::chrono::seconds(s); },
         "fail when the run has not started after this many seconds (default 120)")
      ->check(CLI::Range(1, 86400));
  app.add_option("--log-level", o.log_level, "trace|debug|info|warn|error (default: SPDLOG_LEVEL or info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
  add_rt_priority_option(app, o.rt_priority);
}

void add_agent_options(CLI::App& app, AgentOptions& o) {
  add_common_options(app, o);
  app.add_option("--uav", o.uav, "the UAV this agent flies (a topology node)")->required();
}

void add_monitor_options(CLI::App& app, AgentOptions& o) {
  add_common_options(app, o);
  app.add_option("--out", o.out, "output folder for trajectory.csv and summary.json (default out/<scenario>)");
  app.add_flag("--plain", o.plain, "plain line-per-interval progress even on a terminal");
  add_http_options(app, o);
}

void add_http_options(CLI::App& app, AgentOptions& o) {
  app.add_option("--http", o.http,
                 "[ADDR:]PORT: serve a live dashboard and the Foxglove WebSocket protocol there "
                 "(default address 127.0.0.1; port 0: any free port; default: off)");
  app.add_flag("--http-keep", o.http_keep,
               "with --http: keep serving after the run has ended, until interrupted");
}

std::vector<std::string> http_args(const AgentOptions& o) {
  std::vector<std::string> a;
  if (!o.http.empty()) a = {"--http", o.http};
  if (o.http_keep) a.push_back("--http-keep");
  return a;
}

void finish_options(AgentOptions& o) {
  if (!o.http.empty()) web::parse_listen(o.http, "--http");  // a clear error before anything starts
  if (o.http_keep && o.http.empty()) throw std::invalid_argument("--http-keep needs --http [ADDR:]PORT");
  if (!o.dds.discovery_server.empty()) {
    if (o.dds.discovery == Discovery::kStatic)
      throw std::invalid_argument("--discovery static and --discovery-server exclude each other");
    parse_server_address(o.dds.discovery_server, "--discovery-server");
    o.dds.discovery = Discovery::kServer;
  }
  if (!o.dds.hosts.empty()) {
    if (o.dds.discovery != Discovery::kStatic)
      throw std::invalid_argument("--hosts is for --discovery static only");
    parse_hosts(o.dds.hosts);  // refuse a bad map before anything starts
  }
  check_dds_options(o.dds);
  if (o.dds.run.empty()) o.dds.run = std::filesystem::path(o.scenario).stem().string();
  for (char c : o.dds.run)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-' || c == '.'))
      throw std::invalid_argument("--run " + o.dds.run + ": use letters, digits, '_', '-', '.'");
}

std::vector<std::string> common_args(const AgentOptions& o, const std::string& scenario) {
  std::vector<std::string> a = {"--scenario", scenario, "--domain", std::to_string(o.dds.domain),
                                "--run", o.dds.run, "--clock",
                                o.clock == Clock::kLockstep ? "lockstep" : "realtime",
                                "--batch", std::to_string(o.batch), "--transport", o.dds.transport,
                                "--stall-timeout", std::to_string(o.stall_timeout.count()),
                                "--start-timeout", std::to_string(o.start_timeout.count())};
  if (o.clock == Clock::kRealtime)
    a.insert(a.end(), {"--rate", std::to_string(o.rate), "--publish-rate", std::to_string(o.publish_rate)});
  if (o.clock == Clock::kRealtime && o.playout_ms >= 0) a.insert(a.end(), {"--playout", std::to_string(o.playout_ms)});
  if (!o.dds.discovery_server.empty()) a.insert(a.end(), {"--discovery-server", o.dds.discovery_server});
  if (o.dds.discovery == Discovery::kStatic)
    a.insert(a.end(), {"--discovery", "static", "--id-base", std::to_string(o.dds.id_base)});
  if (!o.dds.hosts.empty()) a.insert(a.end(), {"--hosts", o.dds.hosts});
  if (!o.log_level.empty()) a.insert(a.end(), {"--log-level", o.log_level});
  if (!o.dds.security_dir.empty()) a.insert(a.end(), {"--security", o.dds.security_dir});
  if (o.rt_priority >= 0)
    a.insert(a.end(), {"--rt-priority", o.rt_priority == 0 ? "off" : std::to_string(o.rt_priority)});
  return a;
}

void setup_logging(const std::string& name, const std::string& level) {
  auto logger = spdlog::stderr_color_mt(name.empty() ? "wingman" : name);
  logger->set_pattern("[%H:%M:%S.%e] [%n] [%l] %v");
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::info);
  spdlog::cfg::load_env_levels();
  if (!level.empty()) spdlog::set_level(spdlog::level::from_str(level));
}

}  // namespace wingman::agents
