// cli/cli_suggest.h: CLI11 parse errors that name what was mistyped. CLI11 reports an
// unknown command as "A subcommand is required" and an unknown option as "The following
// arguments were not expected: ..."; these functions find the unknown name in the command line
// and suggest the closest known ones (util/suggest.h).
#pragma once

#include <string>
#include <vector>

namespace CLI {
class App;
class ParseError;
}  // namespace CLI

namespace wingman::cli {

/// The first name in `args` (the command line without the program) that `app` does not know,
/// explained: "'simm' is not a command of wingman (did you mean 'sim'?)" when a command is
/// expected (the app or subcommand reached has subcommands and no positional arguments), or
/// "--contoller is not an option of wingman sim (did you mean '--controller'?)". With no close
/// name the message lists the commands, or points to --help for the options. `program` names
/// the top app in the message. Values of options (and everything after "--") are skipped.
/// Empty when every command and option name is known.
std::string unknown_name(const CLI::App& app, const std::vector<std::string>& args,
                         const std::string& program);

/// A main's handling of CLI11's parse error `e` for `app` parsed from argc/argv: help and
/// version are printed by app.exit() (returns 0); when the command line holds an unknown
/// command or option name, unknown_name()'s message and CLI11's "Run with --help" hint go to
/// stderr instead of CLI11's message (returns 2); any other error is printed by app.exit()
/// (returns 2; a value out of range names its option and the range: CLI::Range).
int report_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc,
                       const char* const* argv);

}  // namespace wingman::cli
