#include "topology_cmd.h"

#include <csignal>
#include <filesystem>
#include <iostream>
#include <memory>

#include "wingman/topology/formation.h"
#include "wingman/topology/generate.h"
#include "wingman/util/process.h"
#include "wingman/web/editor_server.h"

namespace wingman::cli {
namespace topo = wingman::topology;

namespace {

constexpr int kOk = 0;
constexpr int kInvalid = 2;  ///< invalid input (file, options); every problem is on stderr

/// Loads a topology; on failure prints every problem to stderr and returns empty.
std::unique_ptr<topo::Formation> load_or_report(const std::string& path) {
  try {
    return std::make_unique<topo::Formation>(topo::load_topology(path));
  } catch (const topo::TopologyError& e) {
    for (const auto& p : e.problems()) std::cerr << "error: " << p.to_string() << '\n';
    std::cerr << path << ": " << e.problems().size() << " problem"
              << (e.problems().size() == 1 ? "" : "s") << "; not a valid topology\n";
  }
  return nullptr;
}

std::string summary(const topo::Formation& f) {
  std::string s = f.name() + ": " + std::to_string(f.size()) + " UAV" + (f.size() == 1 ? "" : "s") +
                  ", depth " + std::to_string(f.depth()) + ", lead " + f.uav(f.lead()).id;
  const auto b = f.backup_count();
  s += ", " + std::to_string(b) + " backup link" + (b == 1 ? "" : "s");
  return s;
}

void show_tree(const topo::Formation& f, std::ostream& os) {
  os << summary(f) << '\n';
  // Iterative depth-first walk; `prefix` holds the tree drawing of the ancestors.
  struct Item {
    topo::UavIndex uav;
    std::string prefix;
    bool last;
  };
  std::vector<Item> stack{{f.lead(), "", true}};
  while (!stack.empty()) {
    Item it = std::move(stack.back());
    stack.pop_back();
    const topo::Uav& u = f.uav(it.uav);
    std::string line;
    std::string child_prefix;
    if (!u.leader) {
      line = u.id + "  (lead)";
    } else {
      line = it.prefix + (it.last ? "└── " : "├── ") + u.id + "  depth " + std::to_string(u.depth);
      child_prefix = it.prefix + (it.last ? "    " : "│   ");
    }
    if (!u.backups.empty()) {
      line += "  backup:";
      for (std::size_t k = 0; k < u.backups.size(); ++k)
        line += (k ? ", " : " ") + f.uav(u.backups[k]).id;
    }
    os << line << '\n';
    for (std::size_t k = u.children.size(); k-- > 0;)
      stack.push_back(Item{u.children[k], child_prefix, k + 1 == u.children.size()});
  }
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

int render(const std::string& path, const std::string& out) {
  std::string format;
  if (ends_with(out, ".svg")) format = "svg";
  if (ends_with(out, ".png")) format = "png";
  if (format.empty()) {
    std::cerr << "error: -o " << out << ": expected a file name ending in .svg or .png\n";
    return kInvalid;
  }
  auto f = load_or_report(path);
  if (!f) return kInvalid;
  util::ProcessResult r;
  try {
    r = util::run_process({"dot", "-T" + format}, topo::draw_dot(*f), std::chrono::minutes(2));
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << " (install graphviz: scripts/install-deps.sh)\n";
    return 1;
  }
  if (r.timed_out || r.exit_code != 0 || r.out.empty()) {
    std::cerr << "error: graphviz 'dot' failed"
              << (r.timed_out ? " (timed out)"
                              : r.term_signal ? " (signal " + std::to_string(r.term_signal) + ")"
                                              : " (exit " + std::to_string(r.exit_code) + ")")
              << ": " << r.err << '\n';
    return 1;
  }
  try {
    util::write_file_atomic(out, r.out);
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  std::cout << "wrote " << out << " (" << r.out.size() << " bytes): " << summary(*f) << '\n';
  return kOk;
}

/// Serves the editor until SIGINT or SIGTERM.
int edit(const std::string& path, const std::string& listen, const std::string& shape,
         topo::GenerateOptions gen) {
  web::EditorOptions o;
  std::error_code ec;
  const bool exists = std::filesystem::exists(path, ec);
  try {
    if (!listen.empty()) o = web::parse_editor_listen(listen, "--http", o);
    if (!shape.empty()) {
      if (exists) {
        std::cerr << "error: --shape starts a new file, and " << path
                  << " exists; open it without --shape, or name a new file\n";
        return kInvalid;
      }
      gen.shape = *topo::parse_shape(shape);
      o.new_text = topo::generate_dot(gen);
    }
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kInvalid;
  }
  // The server thread inherits this mask: the signals reach sigwait below, not a handler.
  sigset_t stop;
  sigemptyset(&stop);
  sigaddset(&stop, SIGINT);
  sigaddset(&stop, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &stop, nullptr);
  std::unique_ptr<web::EditorServer> server;
  try {
    server = std::make_unique<web::EditorServer>(path, o);
  } catch (const topo::TopologyError& e) {
    for (const auto& p : e.problems()) std::cerr << "error: " << p.to_string() << '\n';
    std::cerr << path << ": cannot be opened in the editor; fix it in a text editor "
              << "(wingman topology check " << path << ")\n";
    return kInvalid;
  } catch (const std::invalid_argument& e) {
    std::cerr << "error: " << e.what() << '\n';
    return kInvalid;
  } catch (const std::exception& e) {
    std::cerr << "error: " << e.what() << '\n';
    return 1;
  }
  std::cout << "editing " << server->file()
            << (server->scenario().empty() ? "" : " (the topology of " + server->scenario() + ")")
            << (exists ? "" : " (a new file)") << " at " << server->url()
            << " (Ctrl-C to stop)" << std::endl;
  int sig = 0;
  sigwait(&stop, &sig);
  const auto saves = server->saves();
  server.reset();
  std::cout << "stopped (" << saves << " save" << (saves == 1 ? "" : "s") << ")" << std::endl;
  return kOk;
}

}  // namespace

void add_topology_commands(CLI::App& app, int& exit_code) {
  auto* topology = app.add_subcommand("topology", "Check, show, draw and generate formation graphs");
  topology->require_subcommand(1);

  auto file = std::make_shared<std::string>();
  auto* check = topology->add_subcommand(
      "check", "Validate a topology file: exit 0 with a summary, or 2 with every problem");
  check->add_option("FILE", *file, "topology file (Graphviz DOT digraph)")->required();
  check->callback([file, &exit_code] {
    auto f = load_or_report(*file);
    if (f) std::cout << summary(*f) << '\n';
    exit_code = f ? kOk : kInvalid;
  });

  auto* show = topology->add_subcommand("show", "Print who follows whom as an indented tree");
  show->add_option("FILE", *file, "topology file")->required();
  show->callback([file, &exit_code] {
    auto f = load_or_report(*file);
    if (f) show_tree(*f, std::cout);
    exit_code = f ? kOk : kInvalid;
  });

  auto out = std::make_shared<std::string>();
  auto* draw = topology->add_subcommand("render", "Draw a topology with graphviz dot (SVG or PNG)");
  draw->add_option("FILE", *file, "topology file")->required();
  draw->add_option("-o,--output", *out, "output drawing, OUT.svg or OUT.png")->required();
  draw->callback([file, out, &exit_code] { exit_code = render(*file, *out); });

  auto shape = std::make_shared<std::string>();
  auto opts = std::make_shared<topo::GenerateOptions>();
  auto listen = std::make_shared<std::string>();
  auto* ed = topology->add_subcommand(
      "edit", "Edit a topology in the browser, checked as you go (serves a page on loopback)");
  ed->add_option("FILE", *file,
                 "topology file to edit (a new one is started when it does not exist), or a "
                 "scenario (.yaml): its topology, with its uavs: kept in step")
      ->required();
  ed->add_option("--http", *listen,
                 "[ADDR:]PORT to serve the editor on (default 127.0.0.1:" +
                     std::to_string(web::kDefaultEditorPort) + "; 0: any free port)");
  ed->add_option("--shape", *shape, "start a new FILE from this shape: chain|star|tree|v|random")
      ->check(CLI::IsMember({"chain", "star", "tree", "v", "random"}));
  ed->add_option("--n", opts->n, "with --shape: UAVs including the lead")->capture_default_str();
  ed->add_option("--branching", opts->branching, "with --shape tree: children per UAV")
      ->capture_default_str();
  ed->add_option("--seed", opts->seed, "with --shape random: the seed")->capture_default_str();
  ed->callback([file, listen, shape, opts, &exit_code] {
    exit_code = edit(*file, *listen, *shape, *opts);
  });

  auto* gen = topology->add_subcommand("generate", "Write a valid topology of a given shape");
  gen->add_option("--shape", *shape, "chain|star|tree|v|random")
      ->required()
      ->check(CLI::IsMember({"chain", "star", "tree", "v", "random"}));
  gen->add_option("--n", opts->n, "UAVs including the lead (1.." +
                                      std::to_string(topo::kMaxUavs) + ")")
      ->required();
  gen->add_option("--branching", opts->branching, "children per UAV for --shape tree")
      ->capture_default_str();
  gen->add_option("--seed", opts->seed, "seed for --shape random")->capture_default_str();
  gen->add_option("-o,--output", *out, "output file (default: standard output)");
  gen->callback([shape, opts, out, &exit_code] {
    opts->shape = *topo::parse_shape(*shape);
    std::string dot;
    try {
      dot = topo::generate_dot(*opts);
      topo::parse_topology(dot, "generated");  // always-on check of the generator itself
    } catch (const std::exception& e) {
      std::cerr << "error: " << e.what() << '\n';
      exit_code = kInvalid;
      return;
    }
    if (out->empty()) {
      std::cout << dot;
    } else {
      try {
        util::write_file_atomic(*out, dot);
      } catch (const std::exception& e) {
        std::cerr << "error: " << e.what() << '\n';
        exit_code = 1;
        return;
      }
    }
    exit_code = kOk;
  });
}

}  // namespace wingman::cli
