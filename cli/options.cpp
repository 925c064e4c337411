#include "options.h"

#include <sstream>
#include <stdexcept>

#include "wingman/protocol/codec.h"
#include "wingman/runtime/process.h"
#include "wingman/web/live_server.h"

namespace wingman::cli {

using runtime::kDefaultRtPriority;
using runtime::parse_rt_priority;
using transport::Clock;
using transport::Discovery;

void add_rt_priority_option(CLI::App& app, int& target) {
  app.add_option_function<std::string>(
         "--rt-priority", [&target](const std::string& v) { target = parse_rt_priority(v); },
         "auto (default: realtime runs in SCHED_RR priority " + std::to_string(kDefaultRtPriority) +
             " when permitted, as root or with CAP_SYS_NICE or `ulimit -r`, normal scheduling "
             "otherwise; lockstep runs in normal scheduling), off (normal scheduling) or 1..99 "
             "(SCHED_RR at that priority, or fail): wake-ups preempt the running task instead of "
             "waiting for its slice")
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


namespace {
/// Checks a GUID prefix (transport::parse_guid_prefix), or with `list` several separated by
/// commas, before an option's callback runs, so that a bad one is a usage error (exit 2) naming
/// `what`.
CLI::Validator guid_prefixes(const std::string& what, bool list) {
  return CLI::Validator(
      [what, list](std::string& v) -> std::string {
        std::istringstream items(v);
        try {
          if (!list) transport::parse_guid_prefix(v, what);
          for (std::string p; list && std::getline(items, p, ',');) transport::parse_guid_prefix(p, what);
        } catch (const std::invalid_argument& e) {
          return e.what();
        }
        return "";
      },
      "GUID-PREFIX");
}
}  // namespace

void add_domain_option(CLI::App& app, int& domain) {
  app.add_option("--domain", domain, "DDS domain id (0.." + std::to_string(transport::kMaxDomain) + ")")
      ->check(CLI::Range(0, transport::kMaxDomain))
      ->capture_default_str();
}

void add_clock_option(CLI::App& app, transport::Clock& clock) {
  app.add_option_function<std::string>(
         "--clock",
         [&clock](const std::string& v) { clock = v == "realtime" ? Clock::kRealtime : Clock::kLockstep; },
         "lockstep (default: deterministic) or realtime (wall-clock paced)")
      ->check(CLI::IsMember({"lockstep", "realtime"}));
}

void add_pacing_options(CLI::App& app, runtime::RunOptions& o, Pacing pacing) {
  app.add_option("--rate", o.rate, "realtime: sim seconds per wall second")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  if (pacing == Pacing::kTuned) {
    app.add_option("--publish-rate", o.publish_rate,
                   "realtime: messages per wall second of each agent [Hz]; steps are computed in "
                   "chunks of one period")
        ->check(CLI::Range(1.0, 10000.0))
        ->capture_default_str();
    app.add_option("--playout", o.playout_ms,
                   "realtime: a jitter buffer: fly on each leader's trajectory delayed by at least "
                   "this [ms of wall time], more while its samples come later (a smooth reference "
                   "instead of a staircase of held samples); 0: its newest sample as soon as it "
                   "arrives; default: four publish periods")
        ->check(CLI::Range(0.0, 60000.0));
  }
  app.add_option("--batch", o.batch, "lockstep: steps per DDS message (default 0: as many as one message holds, e.g. "
      "1462 for the Silver Fox recorded every 10 steps)")
      ->check(CLI::Range(std::size_t{0}, protocol::kMaxValues))
      ->capture_default_str();
}

void add_transport_option(CLI::App& app, transport::Transport& t, const std::string& help) {
  app.add_option_function<std::string>(
         "--transport", [&t](const std::string& v) { t = transport::parse_transport(v); },
         help.empty() ? "udp (default: UDPv4 only) or shm (Fast DDS built-in: shared memory "
                        "between processes on one host, UDP otherwise)"
                      : help)
      ->check(CLI::IsMember({"udp", "shm"}));
}

void add_timeout_options(CLI::App& app, runtime::RunOptions& o, const std::string& start_help) {
  app.add_option_function<int>(
         "--stall-timeout", [&o](int s) { o.stall_timeout = std::chrono::seconds(s); },
         "fail after this many seconds without progress (default 30)")
      ->check(CLI::Range(1, 86400));
  app.add_option_function<int>(
         "--start-timeout",
         [&o](int s) {
           o.start_timeout = std::chrono::seconds(s);
           o.start_timeout_given = true;
         },
         start_help.empty() ? "fail when not every agent is ready after this many seconds (default 120)"
                            : start_help)
      ->check(CLI::Range(1, 86400));
}

void add_log_level_option(CLI::App& app, std::string& level, const std::string& whose) {
  app.add_option("--log-level", level,
                 whose + " log level: trace|debug|info|warn|error|critical|off (default: "
                         "SPDLOG_LEVEL or info)")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "error", "critical", "off"}));
}

void add_run_options(CLI::App& app, runtime::RunOptions& o) {
  app.add_option("--scenario", o.scenario, "scenario file (YAML)")->required();
  add_domain_option(app, o.dds.domain);
  app.add_option("--run", o.dds.run, "run id: the DDS partition (default: the scenario file's stem)");
  add_clock_option(app, o.clock);
  add_pacing_options(app, o, Pacing::kTuned);
  add_transport_option(app, o.dds.transport);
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
  app.add_option_function<int>(
         "--resolve-timeout", [&o](int s) { o.dds.resolve_timeout = std::chrono::seconds(s); },
         "seconds a DNS name of --discovery-server or --hosts may take to resolve (asked again "
         "every 0.5 s; a pod's or a Service's name appears after it starts); default 0: asked once")
      ->check(CLI::Range(0, 86400));
  app.add_option("--security", o.dds.security_dir,
                 "DDS-Security folder (wingman security init): authenticate, check permissions and "
                 "protect traffic; this process uses its own identity in it")
      ->check(CLI::ExistingDirectory);
  app.add_option_function<std::string>(
         "--control-from",
         [&o](const std::string& v) {
           o.dds.control_from.clear();
           std::istringstream items(v);
           for (std::string p; std::getline(items, p, ',');)
             o.dds.control_from.push_back(
                 transport::format_guid_prefix(transport::parse_guid_prefix(p, "--control-from")));
         },
         "obey control messages (START, STOP, ...) only from these participants, GUID prefixes "
         "separated by commas (wingman run passes its launcher's and its monitor's); default: from "
         "any (docs/security.md#control-only-from-the-run)")
      ->check(guid_prefixes("--control-from", true));
  app.add_option_function<std::string>(
         "--guid-prefix",
         [&o](const std::string& v) {
           o.dds.guid_prefix = transport::format_guid_prefix(transport::parse_guid_prefix(v, "--guid-prefix"));
         },
         "this participant's RTPS GUID prefix, twelve hex bytes separated by dots (wingman run "
         "gives its monitor one; default: Fast DDS's own; ignored with --security)")
      ->check(guid_prefixes("--guid-prefix", false));
  app.add_option("--participant-id", o.dds.participant_id,
                 "RTPS participant id (default: the first free one; with static discovery, the "
                 "host map's)")
      ->check(CLI::Range(-1, 32000));
  add_timeout_options(app, o, "fail when the run has not started after this many seconds (default 120)");
  add_log_level_option(app, o.log_level, "this process's");
  add_rt_priority_option(app, o.rt_priority);
}

void add_agent_options(CLI::App& app, runtime::AgentOptions& o) {
  add_run_options(app, o);
  app.add_option("--uav", o.uav, "the UAV this agent flies (a topology node)")->required();
}

void add_monitor_options(CLI::App& app, runtime::MonitorOptions& o) {
  add_run_options(app, o);
  app.add_option("--out", o.out, "output folder for trajectory.csv and summary.json (default out/<scenario>)");
  app.add_flag("--plain", o.plain, "plain line-per-interval progress even on a terminal");
  add_http_options(app, o);
  app.add_option_function<std::string>(
         "--attach",
         [&o](const std::string& run) {
           // --run (defined first, so parsed first) may say the same
           if (!o.dds.run.empty() && o.dds.run != run)
             throw CLI::ValidationError("--attach " + run, "--run says another run: " + o.dds.run);
           o.attach = true;
           o.dds.run = run;
         },
         "RUN: join the running formation of run RUN (the same --scenario, --domain and discovery "
         "options as the run) read-only, from the step it joins, and leave on Ctrl-C without "
         "effect on the run; records only with --out (docs/distributed.md#attaching-a-monitor)");
  app.add_flag("--take-over", o.take_over,
               "with --attach, realtime: be the run's monitor again (wingman run starts one when its "
               "monitor dies): continue the records in --out after a marked gap");
}

void add_http_options(CLI::App& app, runtime::MonitorOptions& o) {
  app.add_option("--http", o.http,
                 "[ADDR:]PORT: serve a live dashboard and the Foxglove WebSocket protocol there "
                 "(default address 127.0.0.1; port 0: any free port; default: off)");
  app.add_flag("--http-keep", o.http_keep,
               "with --http: keep serving after the run has ended, until interrupted");
  app.add_flag("--http-control", o.http_control,
               "with --http and --clock realtime: the dashboard may re-parent followers live; "
               "commands need the token printed at start (default: off, the port is read-only)");
  app.add_option("--write-events", o.write_events,
                 "FILE: write the run's operator events (live re-parentings) as an events file "
                 "that `wingman sim SCENARIO --events FILE` replays");
}





void check_http_options(const runtime::MonitorOptions& o) {
  if (!o.http.empty()) web::parse_listen(o.http, "--http");  // a clear error before anything starts
  if (o.http_keep && o.http.empty()) throw std::invalid_argument("--http-keep needs --http [ADDR:]PORT");
  if (o.http_control && o.http.empty()) throw std::invalid_argument("--http-control needs --http [ADDR:]PORT");
  if (o.http_control && o.clock != runtime::Clock::kRealtime)
    throw std::invalid_argument(
        "--http-control steers a realtime run (--clock realtime): a lockstep run is byte-identical "
        "to `wingman sim` and far too fast to steer; schedule the switch in the scenario's events "
        "instead");
}

void finish_monitor_options(runtime::MonitorOptions& o) {
  check_http_options(o);
  if (o.take_over && !o.attach) throw std::invalid_argument("--take-over needs --attach RUN");
  if (o.take_over && o.clock != runtime::Clock::kRealtime)
    throw std::invalid_argument("--take-over is for realtime runs: in lockstep the records are the "
                                "monitor's job, and a run whose monitor died ends");
  if (o.take_over && o.out.empty()) throw std::invalid_argument("--take-over needs --out DIR (the run's records)");
  if (o.attach && !o.take_over && o.http_control)
    throw std::invalid_argument("--http-control with --attach: an attached monitor is read-only");
  if (o.attach && !o.take_over && !o.write_events.empty())
    throw std::invalid_argument("--write-events with --attach: an attached monitor sees only the events "
                                "after it joined");
  runtime::finish_options(o);
}

}  // namespace wingman::cli
