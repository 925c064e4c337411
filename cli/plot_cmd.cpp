#include "plot_cmd.h"

#include "errors.h"

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <nlohmann/json.hpp>
#include <sstream>

#include "wingman/scenario/scenario.h"
#include "wingman/sim/sim.h"
#include "wingman/topology/generate.h"
#include "wingman/util/process.h"

namespace wingman::cli {
namespace fs = std::filesystem;

namespace {

/// One recorded run: rows per UAV of trajectory.csv and gains.csv.
struct Run {
  nlohmann::json summary;
  std::map<std::string, std::vector<std::vector<double>>> traj, gains;  ///< uav -> rows (t first)
};

std::map<std::string, std::vector<std::vector<double>>> read_csv(const fs::path& p,
                                                                 std::size_t columns) {
  std::ifstream in(p);
  if (!in) throw std::runtime_error("cannot read " + p.string());
  std::map<std::string, std::vector<std::vector<double>>> rows;
  std::string line;
  std::getline(in, line);  // header
  std::size_t n = 1;
  while (std::getline(in, line)) {
    ++n;
    std::vector<std::string> cells;
    std::stringstream ss(line);
    for (std::string c; std::getline(ss, c, ',');) cells.push_back(c);
    if (cells.size() != columns)
      throw std::runtime_error(p.string() + ":" + std::to_string(n) + ": expected " +
                               std::to_string(columns) + " columns, got " +
                               std::to_string(cells.size()));
    std::vector<double> v;
    v.push_back(std::strtod(cells[0].c_str(), nullptr));
    for (std::size_t k = 2; k < cells.size(); ++k) v.push_back(std::strtod(cells[k].c_str(), nullptr));
    rows[cells[1]].push_back(std::move(v));
  }
  return rows;
}

Run load_run(const fs::path& dir, const scenario::Scenario& s) {
  Run r;
  std::ifstream js(dir / "summary.json");
  if (!js) throw std::runtime_error("cannot read " + (dir / "summary.json").string());
  r.summary = nlohmann::json::parse(js);
  r.traj = read_csv(dir / "trajectory.csv", 2 + s.state_names.size() + s.input_names.size());
  r.gains = read_csv(dir / "gains.csv", 2 + s.channel_names.size());
  return r;
}

/// `text` as a gnuplot single-quoted string (no backslash escapes; a quote is doubled).
/// Everything that prints a name (titles, legends, labels) is also set `noenhanced`: gnuplot's
/// enhanced text would turn "v7_switch" into "v7" with a subscript "switch". Only the axis
/// labels with formulas (x_m, ||Theta||_F) are `enhanced` (the flag of a label persists).
std::string gs(const std::string& text) {
  std::string out = "'";
  for (char c : text) out += c == '\'' ? std::string("''") : std::string(1, c);
  return out + "'";
}

std::string q(const fs::path& p) { return gs(p.string()); }

/// Writes `rows` of one UAV in display units: t, then the selected columns.
void write_tsv(const fs::path& p, const std::vector<std::vector<double>>& rows,
               const std::vector<double>& factor) {
  std::ofstream out(p);
  for (const auto& r : rows) {
    out << r[0];
    for (std::size_t k = 0; k < factor.size(); ++k) out << '\t' << r[k + 1] * factor[k];
    out << '\n';
  }
}

std::string color_for(double err_over_tol, bool converged) {
  if (converged) return "#9be39b";
  return err_over_tol < 10 ? "#ffc46b" : "#ff7b7b";
}

}  // namespace

std::vector<std::string> make_plots(const std::string& dir_text) {
  const fs::path dir = fs::absolute(dir_text);
  const bool comparison = fs::exists(dir / "mrac/summary.json") && fs::exists(dir / "fixed/summary.json");
  const fs::path main_dir = comparison ? dir / "mrac" : dir;
  std::ifstream js(main_dir / "summary.json");
  if (!js) throw std::runtime_error("cannot read " + (main_dir / "summary.json").string() +
                                    " (a folder written by wingman sim, run or compare)");
  const auto summary = nlohmann::json::parse(js);
  const scenario::Scenario s = scenario::load_scenario(summary.at("scenario_file").get<std::string>());
  const Run run = load_run(main_dir, s);
  Run fixed;
  if (comparison) fixed = load_run(dir / "fixed", s);
  const std::string controller = comparison ? "adaptive vs fixed" : summary.at("controller").get<std::string>();

  const fs::path plots = dir / "plots", data = plots / "data";
  fs::create_directories(data);
  std::vector<double> fstate, finput;
  for (const auto& u : s.state_units) fstate.push_back(sim::display_unit(u).second);
  for (const auto& u : s.input_units) finput.push_back(sim::display_unit(u).second);
  std::vector<double> all = fstate;
  all.insert(all.end(), finput.begin(), finput.end());

  std::vector<std::string> figures;
  std::ostringstream gp;  // the plotting commands; run once per terminal
  const std::size_t ns = s.state_names.size();
  std::vector<topology::UavIndex> followers;
  for (topology::UavIndex i : s.formation.topological_order())
    if (s.formation.uav(i).leader) followers.push_back(i);

  for (const auto& [id, rows] : run.traj) write_tsv(data / (id + ".tsv"), rows, all);
  if (comparison)
    for (const auto& [id, rows] : fixed.traj) write_tsv(data / (id + "_fixed.tsv"), rows, all);

  // One multiplot per follower: each of `names` (columns from `first_col` on in the .tsv files)
  // of the follower against its leader, and the fixed run's follower after a comparison.
  auto panels = [&](const std::string& file, const std::string& title, const std::string& f,
                    const std::string& l, const std::vector<std::string>& names,
                    const std::vector<std::string>& units, int first_col) {
    figures.push_back("plots/" + file);
    gp << "set output " << q(plots / (file + ".EXT")) << "\n"
       << "set multiplot layout " << (names.size() + 1) / 2 << ",2 title "
       << gs(title + " (" + controller + ")") << " noenhanced\n";
    for (std::size_t k = 0; k < names.size(); ++k) {
      const int col = first_col + static_cast<int>(k);
      gp << "set xlabel 't [s]'\nset ylabel "
         << gs(names[k] + " [" + sim::display_unit(units[k]).first + "]") << " noenhanced\n"
         << "plot " << q(data / (f + ".tsv")) << " u 1:" << col << " w l lw 1.5 t "
         << gs(f + (comparison ? " adaptive" : "")) << " noenhanced, " << q(data / (l + ".tsv"))
         << " u 1:" << col << " w l dt 2 lw 1.5 t " << gs(l + " (leader)") << " noenhanced";
      if (comparison)
        gp << ", " << q(data / (f + "_fixed.tsv")) << " u 1:" << col << " w l dt 3 lw 1.5 t "
           << gs(f + " fixed") << " noenhanced";
      gp << "\n";
    }
    gp << "unset multiplot\n";
  };
  for (topology::UavIndex i : followers) {
    const std::string f = s.formation.uav(i).id, l = s.formation.uav(*s.formation.uav(i).leader).id;
    // (a) states, follower against its leader (paper figures 2-5); (b) inputs (figure 6)
    panels("states_" + f, s.name + ": " + f + " and its leader " + l, f, l, s.state_names,
           s.state_units, 2);
    panels("inputs_" + f, s.name + ": inputs of " + f, f, l, s.input_names, s.input_units,
           2 + static_cast<int>(ns));
  }

  // (c) tracking-error norm of every follower, log scale: the convergence picture
  // The run's events (summary.json "events"): switches change whom a follower is measured
  // against; every event is marked on the error figure.
  const nlohmann::json events = summary.value("events", nlohmann::json::array());
  auto leader_at = [&](const std::string& f, double t) {
    std::string l = s.formation.uav(*s.formation.uav(*s.formation.find(f)).leader).id;
    for (const auto& e : events)
      if (e.at("kind") == "switch" && e.at("uav") == f && e.at("t").get<double>() <= t + 1e-12 &&
          e.at("to").is_string())
        l = e.at("to").get<std::string>();
    return l;
  };
  auto error_file = [&](const Run& r, topology::UavIndex i, const std::string& suffix) {
    const std::string f = s.formation.uav(i).id;
    const auto& fr = r.traj.at(f);
    std::ofstream out(data / (f + "_error" + suffix + ".tsv"));
    for (std::size_t k = 0; k < fr.size(); ++k) {  // rows of one step share their index
      const auto& lr = r.traj.at(leader_at(f, fr[k][0]));
      if (lr.empty()) break;
      const auto& lk = lr[std::min(k, lr.size() - 1)];  // a leader that left: its last row
      double e2 = 0;
      for (std::size_t j = 1; j <= ns; ++j) e2 += (fr[k][j] - lk[j]) * (fr[k][j] - lk[j]);
      out << fr[k][0] << '\t' << std::max(std::sqrt(e2), 1e-300) << '\n';
    }
  };
  figures.push_back("plots/error");
  gp << "set output " << q(plots / "error.EXT") << "\nset logscale y\nset format y '10^{%L}'\n"
     << "set title "
     << gs(s.name + ": tracking error of every follower against its leader (" + controller + ")")
     << " noenhanced\nset xlabel 't [s]'\nset ylabel '||x - x_m|| (SI: m/s, rad, rad/s)' enhanced\n";
  int mark = 0;
  for (const auto& e : events) {
    const double t = e.at("t").get<double>();
    std::string what = e.at("uav").get<std::string>() + " " + e.at("kind").get<std::string>();
    if (e.at("kind") == "switch" && e.at("to").is_string()) what += " to " + e.at("to").get<std::string>();
    if ((e.at("kind") == "cut" || e.at("kind") == "restored") && e.at("from").is_string())
      what = e.at("from").get<std::string>() + " -> " + e.at("uav").get<std::string>() + " " +
             e.at("kind").get<std::string>();
    ++mark;
    gp << "set arrow from " << t << ", graph 0 to " << t << ", graph 1 nohead dt 2 lc rgb '#888888'\n"
       << "set label " << mark << " " << gs(what) << " at " << t << ", graph " << 0.98 - 0.04 * (mark % 6)
       << " left offset 0.5,0 font ',8' tc rgb '#555555' noenhanced\n";
  }
  gp << "plot ";
  for (std::size_t n = 0; n < followers.size(); ++n) {
    const auto i = followers[n];
    error_file(run, i, "");
    gp << (n ? ", " : "") << q(data / (s.formation.uav(i).id + "_error.tsv")) << " u 1:2 w l lw 1.2 t "
       << gs(s.formation.uav(i).id + (comparison ? " adaptive" : "")) << " noenhanced";
    if (comparison) {
      error_file(fixed, i, "_fixed");
      gp << ", " << q(data / (s.formation.uav(i).id + "_error_fixed.tsv")) << " u 1:2 w l dt 3 t "
         << gs(s.formation.uav(i).id + " fixed") << " noenhanced";
    }
  }
  gp << "\nunset logscale y\nset format y '%g'\nunset title\nunset arrow\nunset label\n";

  // (d) adaptive gain norms
  figures.push_back("plots/gains");
  gp << "set output " << q(plots / "gains.EXT") << "\nset title "
     << gs(s.name + ": adaptive gain norms ||Theta||_F") << " noenhanced\n"
     << "set xlabel 't [s]'\nset ylabel '||Theta||_F' enhanced\nplot ";
  bool first = true;
  for (topology::UavIndex i : followers) {
    const std::string f = s.formation.uav(i).id;
    write_tsv(data / (f + "_gains.tsv"), run.gains.at(f), std::vector<double>(s.channel_names.size(), 1.0));
    for (std::size_t c = 0; c < s.channel_names.size(); ++c) {
      gp << (first ? "" : ", ") << q(data / (f + "_gains.tsv")) << " u 1:" << c + 2 << " w l t "
         << gs(f + " " + s.channel_names[c]) << " noenhanced";
      first = false;
    }
  }
  gp << "\nunset title\n";

  for (const auto& [term, ext] : {std::pair<std::string, std::string>{"pngcairo size 1400,1000 font 'Sans,10'", "png"},
                                  {"svg size 1400,1000 dynamic font 'Sans,10'", "svg"}}) {
    std::string script = "set terminal " + term + "\nset grid\nset key outside right top\n" + gp.str();
    for (std::size_t at = 0; (at = script.find(".EXT'", at)) != std::string::npos;)
      script.replace(at, 5, "." + ext + "'");
    const util::ProcessResult r = util::run_process({"gnuplot"}, script, std::chrono::minutes(5));
    if (r.timed_out || r.exit_code != 0)
      throw std::runtime_error("gnuplot failed (exit " + std::to_string(r.exit_code) + "): " + r.err);
  }

  // The topology, each UAV coloured by its final error against its leader.
  topology::DrawOptions draw;
  draw.title = s.name + ": final tracking error (" + controller + "); green within tolerance";
  draw.fill_colors.resize(s.formation.size());
  draw.extra_labels.resize(s.formation.size());
  for (const auto& a : summary.at("agents")) {
    const auto i = s.formation.find(a.at("id").get<std::string>());
    if (!i || a.at("leader").is_null()) continue;
    const double e = a.at("final_error_norm").get<double>();
    double ratio = 0;
    for (std::size_t k = 0; k < ns; ++k) {
      const double ek = a.at("final_error").at(s.state_names[k]).get<double>();
      ratio = std::max(ratio, std::fabs(ek) / s.tolerance[static_cast<Eigen::Index>(k)]);
    }
    draw.fill_colors[*i] = color_for(ratio, a.at("converged").get<bool>());
    char buf[64];
    std::snprintf(buf, sizeof buf, "|e| = %.2g", e);
    draw.extra_labels[*i] = buf;
  }
  const std::string dot = topology::draw_dot(s.formation, draw);
  for (const char* fmt : {"svg", "png"}) {
    const util::ProcessResult r = util::run_process({"dot", std::string("-T") + fmt}, dot, std::chrono::minutes(2));
    if (r.exit_code != 0 || r.out.empty()) throw std::runtime_error("graphviz dot failed: " + r.err);
    util::write_file_atomic((plots / (std::string("topology.") + fmt)).string(), r.out);
  }
  figures.push_back("plots/topology");
  return figures;
}

void add_plot_command(CLI::App& app, int& exit_code) {
  auto dir = std::make_shared<std::string>();
  auto* plot = app.add_subcommand("plot", "Figures (PNG and SVG, gnuplot) of a recorded run");
  plot->add_option("DIR", *dir, "a folder written by wingman sim, run or compare --out")->required();
  plot->callback([dir, &exit_code] {
    try {
      const auto figs = make_plots(*dir);
      std::cout << "wrote " << figs.size() << " figures (PNG and SVG) in " << *dir << "/plots\n";
      exit_code = 0;
    } catch (const std::exception& e) {
      print_error(e);
      exit_code = 2;
    }
  });
}

}  // namespace wingman::cli
