// wingman-monitor: watches a formation over DDS (wingman::monitor::Monitor).
//
// Exit codes: 0 converged (or, attached with --attach, detached by Ctrl-C); 1 ran to the end but
// did not converge; 2 a UAV failed, vanished or never appeared, invalid input, or interrupted;
// 3 a UAV was lost without a plan; 4 (--take-over) the records have a gap.
#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <iostream>

#include "cli_suggest.h"
#include "options.h"
#include "wingman/monitor/monitor.h"
#include "wingman/runtime/process.h"
#include "wingman/transport/participant.h"
#include "wingman/topology/formation.h"

int main(int argc, char** argv) {
  using namespace wingman::runtime;
  using wingman::transport::leave_process;
  tune_malloc();
  MonitorOptions o;
  CLI::App app{"wingman-monitor: watch a wingman formation converge, over DDS"};
  wingman::cli::add_monitor_options(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return wingman::cli::report_parse_error(app, e, argc, argv);
  }
  setup_logging("monitor", o.log_level);
  stop_on_signals();
  int rc = code(Exit::kFailed);
  try {
    wingman::cli::finish_monitor_options(o);
    spdlog::debug("scheduling: {}", apply_rt_priority(o.rt_priority, o.clock == wingman::transport::Clock::kRealtime).text);  // its threads inherit it
    o.dds.identity = "monitor";  // used with --security
    wingman::monitor::Monitor m(o);
    rc = m.run();
  } catch (const wingman::topology::TopologyError& e) {
    for (const auto& p : e.problems()) std::cerr << "error: " << p.to_string() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
  }
  leave_process(rc);  // the monitor and its participant are gone: skip Fast DDS's exit sleep
}
