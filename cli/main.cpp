// wingman: the command-line entry point.
//
// Exit codes: 0 success (for sim/compare: converged); 1 a tool or system failure, or a run
// that did not converge; 2 invalid input or usage (every problem on stderr).
#include <CLI/CLI.hpp>
#include <iostream>

#include "compose_cmd.h"
#include "kube_cmd.h"
#include "wingman/transport/participant.h"
#include "plot_cmd.h"
#include "run_cmd.h"
#include "security_cmd.h"
#include "sim_cmd.h"
#include "topology_cmd.h"
#include "cli_suggest.h"

int main(int argc, char** argv) {
  CLI::App app{"wingman: adaptive (MRAC) consensus of UAV formations, one process per UAV"};
  app.require_subcommand(1);
  int exit_code = 0;
  wingman::cli::add_topology_commands(app, exit_code);
  wingman::cli::add_sim_commands(app, exit_code);
  wingman::cli::add_run_command(app, exit_code);
  wingman::cli::add_plot_command(app, exit_code);
  wingman::cli::add_compose_command(app, exit_code);
  wingman::cli::add_kube_command(app, exit_code);
  wingman::cli::add_security_command(app, exit_code);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {  // help: 0; else the message (a typo: the closest names)
    return wingman::cli::report_parse_error(app, e, argc, argv);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  // Every command has closed its files and deleted its participant (wingman run, compose) by
  // now: skip Fast DDS's 100 ms sleep at exit.
  wingman::transport::leave_process(exit_code);
}
