#include "cli_suggest.h"

#include <CLI/CLI.hpp>
#include <iostream>

#include "wingman/util/suggest.h"

namespace wingman::cli {

using util::closest;
using util::did_you_mean;

namespace {

const CLI::Option* find_option(const CLI::App* app, const std::string& name) {
  for (; app; app = app->get_parent())
    for (const CLI::Option* o : app->get_options())
      if (o->nonpositional() && o->check_name(name)) return o;
  return nullptr;
}

const CLI::App* find_subcommand(const CLI::App* app, const std::string& name) {
  for (const CLI::App* sub : app->get_subcommands([](const CLI::App*) { return true; }))
    if (!sub->get_name().empty() && sub->check_name(name)) return sub;
  return nullptr;
}

}  // namespace

std::string unknown_name(const CLI::App& app, const std::vector<std::string>& args,
                         const std::string& program) {
  const CLI::App* cur = &app;
  std::string where = program;
  for (std::size_t k = 0; k < args.size(); ++k) {
    const std::string& a = args[k];
    if (a == "--") break;
    if (a.size() > 1 && a[0] == '-') {
      const bool is_long = a.size() > 2 && a[1] == '-';
      if (!is_long && a.size() > 2) continue;  // -abc: combined short flags or -xVALUE
      const auto eq = a.find('=');
      const std::string name = is_long ? a.substr(0, eq) : a;
      if (const CLI::Option* o = find_option(cur, name)) {
        if (eq == std::string::npos && o->get_items_expected_min() > 0)
          k += static_cast<std::size_t>(o->get_items_expected_min());  // its values
        continue;
      }
      std::vector<std::string> known;
      for (const CLI::App* p = cur; p; p = p->get_parent())
        for (const CLI::Option* o : p->get_options()) {
          for (const auto& l : o->get_lnames()) known.push_back("--" + l);
          for (const auto& s : o->get_snames()) known.push_back("-" + s);
        }
      const auto near = closest(name, known);
      return name + " is not an option of " + where +
             (near.empty() ? " (" + where + " --help lists them)" : did_you_mean(near));
    }
    if (const CLI::App* sub = find_subcommand(cur, a)) {
      cur = sub;
      where += " " + sub->get_name();
      continue;
    }
    const auto subs =
        cur->get_subcommands([](const CLI::App* s) { return !s->get_name().empty(); });
    const bool positionals =
        !cur->get_options([](const CLI::Option* o) { return o->get_positional(); }).empty();
    if (subs.empty() || positionals) continue;  // a positional argument
    std::vector<std::string> names;
    for (const CLI::App* s : subs) names.push_back(s->get_name());
    const auto near = closest(a, names);
    std::string list;
    for (const auto& n : names) list += (list.empty() ? "" : ", ") + n;
    return "'" + a + "' is not a command of " + where +
           (near.empty() ? " (the commands: " + list + ")" : did_you_mean(near));
  }
  return "";
}

int report_parse_error(const CLI::App& app, const CLI::ParseError& e, int argc,
                       const char* const* argv) {
  if (e.get_exit_code() == 0) return app.exit(e);  // --help, --help-all, --version
  std::string program = argc > 0 && argv[0] ? argv[0] : "";
  if (const auto slash = program.rfind('/'); slash != std::string::npos)
    program.erase(0, slash + 1);
  const std::vector<std::string> args(argv + (argc > 0 ? 1 : 0), argv + argc);
  const std::string why = unknown_name(app, args, program);
  if (why.empty()) {
    app.exit(e);
    return 2;
  }
  std::cerr << why << "\nRun with --help for more information.\n";
  return 2;
}

}  // namespace wingman::cli
