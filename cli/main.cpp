// wingman: the command-line entry point.
//
// Exit codes: 0 success (for sim/compare: converged); 1 a tool or system failure, or a run
// that did not converge; 2 invalid input or usage (every problem on stderr).
#include <CLI/CLI.hpp>
#include <iostream>

#include "compose_cmd.h"
#include "kube_cmd.h"
#include "wingman/agents/dds.h"
#include "plot_cmd.h"
#include "run_cmd.h"
#include "security_cmd.h"
#include "sim_cmd.h"
#include "topology_cmd.h"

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
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::ParseError& e) {
    app.exit(e);  // prints the message and usage hint
    return 2;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  // Every command has closed its files and deleted its participant (wingman run, compose) by
  // now: skip Fast DDS's 100 ms sleep at exit.
  wingman::agents::leave_process(exit_code);
}
