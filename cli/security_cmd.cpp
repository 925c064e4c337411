// `wingman security init SCENARIO|TOPOLOGY -o DIR [--protection none|sign|encrypt] [--days N]`:
// a CA, one identity per UAV and for the monitor and the launcher, governance, and one signed
// permissions document per identity, from the formation's topology and, for a scenario, its
// faults (backups, switch targets, the no-leader policy: security/security.h has the
// folder's layout and what each identity may do). Run again after a topology edit: keys and
// valid certificates are kept, governance and permissions are written again.
//
// Exit codes: 0 written; 2 invalid input (a bad topology, scenario or folder); 1 a failure of
// OpenSSL or the file system.
#include "security_cmd.h"

#include <filesystem>
#include <iostream>

#include "errors.h"
#include "wingman/security/security.h"
#include "wingman/scenario/scenario.h"
#include "wingman/topology/formation.h"

namespace wingman::cli {
namespace fs = std::filesystem;

namespace {

struct InitArgs {
  std::string input, dir, protection = "encrypt";
  int days = 365;
};

int init(const InitArgs& a) {
  scenario::Scenario s;  // a bare topology: its formation, no faults
  security::InitOptions o;
  try {
    o.protection = security::parse_protection(a.protection);
    o.days = a.days;
    if (fs::path(a.input).extension() == ".dot")
      s.formation = topology::load_topology(a.input);
    else
      s = scenario::load_scenario(a.input);
  } catch (const std::exception& e) {
    print_error(e);
    return 2;
  }
  try {
    const auto r = security::init(s, a.dir, o);
    std::cout << "wrote " << a.dir << ": CA ca.pem, governance.p7s (protection "
              << security::to_string(o.protection) << "), " << r.identities.size()
              << " identities (" << r.new_keys << " new keys, " << r.kept_keys << " kept; "
              << r.new_certificates << " certificates issued), permissions valid " << o.days
              << " days\n";
    for (const auto& gone : r.removed) std::cout << "removed " << a.dir << "/" << gone << " (not in the topology)\n";
    std::cout << "keep " << a.dir << "/private/ca-key.pem off the formation's hosts; each process "
              << "needs ca.pem, governance.p7s and its own folder (uav/<id>, monitor, launcher)\n";
    return 0;
  } catch (const std::invalid_argument& e) {
    print_error(e);
    return 2;
  } catch (const std::exception& e) {
    print_error(e);
    return 1;
  }
}

}  // namespace

void add_security_command(CLI::App& app, int& exit_code) {
  auto* sec = app.add_subcommand("security", "DDS-Security for a formation");
  sec->require_subcommand(1);
  auto a = std::make_shared<InitArgs>();
  auto* in = sec->add_subcommand(
      "init", "Write a security folder from a scenario or topology: CA, identities, governance, "
              "permissions (again after a topology edit: new permissions, same keys)");
  in->add_option("INPUT", a->input, "scenario (.yaml) or topology (.dot)")->required()->check(CLI::ExistingFile);
  in->add_option("-o,--output", a->dir, "security folder to write (created)")->required();
  in->add_option("--protection", a->protection,
                 "none (authentication and access control only), sign, or encrypt")
      ->check(CLI::IsMember({"none", "sign", "encrypt"}))
      ->capture_default_str();
  in->add_option("--days", a->days, "validity of new certificates and of the permissions [days]")
      ->check(CLI::Range(1, 36500))
      ->capture_default_str();
  in->callback([a, &exit_code] { exit_code = init(*a); });
}

}  // namespace wingman::cli
