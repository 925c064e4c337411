// wingman-monitor: watches a formation over DDS (wingman::agents::Monitor).
//
// Exit codes: 0 converged; 1 ran to the end but did not converge; 2 a UAV failed, vanished or
// never appeared, invalid input, or interrupted.
#include <CLI/CLI.hpp>

#include <spdlog/spdlog.h>

#include <iostream>

#include "wingman/agents/dds.h"
#include "wingman/agents/monitor.h"
#include "wingman/agents/options.h"
#include "wingman/agents/runtime.h"
#include "wingman/topology/formation.h"

int main(int argc, char** argv) {
  using namespace wingman::agents;
  tune_malloc();
  AgentOptions o;
  CLI::App app{"wingman-monitor: watch a wingman formation converge, over DDS"};
  add_monitor_options(app, o);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    const int rc = app.exit(e);
    return rc == 0 ? 0 : 2;
  }
  setup_logging("monitor", o.log_level);
  stop_on_signals();
  int rc = 2;
  try {
    finish_options(o);
    spdlog::debug("scheduling: {}", apply_rt_priority(o.rt_priority).text);  // its threads inherit it
    o.dds.identity = "monitor";  // used with --security
    Monitor m(o);
    rc = m.run();
  } catch (const wingman::topology::TopologyError& e) {
    for (const auto& p : e.problems()) std::cerr << "error: " << p.to_string() << '\n';
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
  }
  leave_process(rc);  // the monitor and its participant are gone: skip Fast DDS's exit sleep
}
