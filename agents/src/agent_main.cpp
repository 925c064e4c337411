// wingman-agent: one UAV of a formation in its own process (wingman::agents::Agent).
//
// Exit codes: 0 the run completed; 2 invalid input, a failure (published as a FAILED status
// with the reason), or SIGINT/SIGTERM; 3 it obeyed a STOP from the monitor or launcher (the
// failure is another process's: the launcher does not report such an agent as lost).
//
// `wingman-agent --fork-server SPACE [--preload SCENARIO]` is how `wingman run` starts its agents
// (util/fork_server.h): one process that is linked and initialised once (and has read the
// scenario and warmed Fast DDS up) and forks a child per UAV, each of which runs agent_main with
// its own arguments, as if exec'd with them.
#include <CLI/CLI.hpp>
#include <spdlog/spdlog.h>

#include <cstring>
#include <memory>

#include "cli_suggest.h"
#include "options.h"
#include "wingman/agents/agent.h"
#include "wingman/runtime/process.h"
#include "wingman/security/security.h"
#include "wingman/transport/participant.h"
#include "wingman/util/fork_server.h"

namespace {

/// The command line: the options and the CLI11 parser that fills them.
struct CommandLine {
  wingman::runtime::AgentOptions o;
  CLI::App app{"wingman-agent: one UAV of a wingman formation, over DDS"};
  CommandLine() { wingman::cli::add_agent_options(app, o); }
};

/// The fork server's, built before it forks: each child parses its own arguments with its copy.
/// Building the parser (some 60 options) is a noticeable part of a child's start, and children
/// start one after another (docs/performance.md#rolling-start).
std::unique_ptr<CommandLine> g_prepared;

[[noreturn]] void agent_main(int argc, char** argv) {
  using namespace wingman::runtime;
  using wingman::transport::leave_process;
  namespace security = wingman::security;
  std::unique_ptr<CommandLine> cl = g_prepared ? std::move(g_prepared) : std::make_unique<CommandLine>();
  AgentOptions& o = cl->o;
  CLI::App& app = cl->app;
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    leave_process(wingman::cli::report_parse_error(app, e, argc, argv));
  }
  setup_logging(o.uav, o.log_level);
  stop_on_signals();
  int rc = code(Exit::kFailed);
  try {
    finish_options(o);
    // Before the participant: its threads inherit the class (forked children start with one thread).
    spdlog::info("scheduling: {}", apply_rt_priority(o.rt_priority, o.clock == wingman::transport::Clock::kRealtime).text);
    o.dds.identity = security::uav_identity(o.uav);  // used with --security
    wingman::agents::Agent a(o);
    wingman::util::report_started();  // our DDS entities exist: the fork server may go on
    rc = a.run();
  } catch (const std::exception& e) {  // the agent (and its participant) is gone here
    spdlog::error("{}", e.what());
  }
  leave_process(rc);  // without Fast DDS's 100 ms sleep at exit
}

}  // namespace

int main(int argc, char** argv) {
  wingman::runtime::tune_malloc();
  if (argc > 1 && std::strcmp(argv[1], "--fork-server") == 0) {
    if (argc > 4 && std::strcmp(argv[3], "--preload") == 0) wingman::agents::preload_scenario(argv[4]);
    wingman::transport::warm_up_for_forks();
    g_prepared = std::make_unique<CommandLine>();
    return wingman::util::serve_forks(argc, argv, [](int ac, char** av) -> int { agent_main(ac, av); });
  }
  agent_main(argc, argv);
}
