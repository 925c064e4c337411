// `wingman run SCENARIO`: the command line of the launcher (launcher/).
#include "run_cmd.h"

#include <iostream>
#include <memory>

#include "errors.h"
#include "options.h"
#include "plot_cmd.h"
#include "wingman/launcher/launcher.h"
#include "wingman/protocol/codec.h"
#include "wingman/runtime/process.h"

namespace wingman::cli {

void add_run_command(CLI::App& app, int& exit_code) {
  auto o = std::make_shared<launcher::LaunchOptions>();
  auto* run = app.add_subcommand(
      "run", "Run the formation distributed: one wingman-agent process per UAV and a monitor");
  run->add_option("SCENARIO", o->scenario, "scenario file (YAML)")->required();
  run->add_option("--out", o->out, "output folder: records and logs/ (default out/<scenario>)");
  add_domain_option(*run, o->dds.domain);
  run->add_option("--run", o->dds.run, "run id, the DDS partition (default: unique)");
  add_clock_option(*run, o->clock);
  add_pacing_options(*run, *o, Pacing::kTuned);
  add_transport_option(*run, o->dds.transport);
  o->dds.discovery = transport::Discovery::kStatic;
  run->add_option_function<std::string>(
         "--discovery",
         [o](const std::string& v) {
           o->discovery_given = true;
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
  add_timeout_options(*run, *o,
                      "fail when not every agent is ready after this many seconds (default 120, or "
                      "1 per UAV above 120 UAVs: the agents start one at a time)");
  run->add_option("--security", o->dds.security_dir,
                  "DDS-Security folder (wingman security init): every process authenticates with "
                  "its own identity; works with --discovery static (default) and simple, not server")
      ->check(CLI::ExistingDirectory);
  add_log_level_option(*run, o->log_level, "agents' and monitor's");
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
  run->callback([o, plots, spawn, &exit_code] {
    o->fork_agents = *spawn == "fork";
    try {
      check_http_options(*o);
    } catch (const std::exception& e) {
      print_error(e);
      exit_code = runtime::code(runtime::Exit::kFailed);
      return;
    }
    exit_code = launcher::launch(*o);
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
