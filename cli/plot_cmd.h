// `wingman plot DIR`: paper-style figures (gnuplot) and the topology coloured by final error;
// used by `--plots` of sim, run and compare.
#pragma once

#include <CLI/CLI.hpp>
#include <string>
#include <vector>

namespace wingman::cli {

void add_plot_command(CLI::App& app, int& exit_code);

/// Writes DIR/plots/*.png and *.svg from DIR/trajectory.csv, gains.csv and summary.json, or,
/// when DIR holds fixed/ and mrac/ (a `wingman compare --out DIR`), both runs overlaid. Returns
/// the figure files written (PNG paths, relative to DIR). Throws std::runtime_error naming the
/// file or tool that failed.
std::vector<std::string> make_plots(const std::string& dir);

}  // namespace wingman::cli
