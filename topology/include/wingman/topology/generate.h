// wingman/topology/generate.h: formation generators and the DOT writer used to draw formations.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "wingman/topology/formation.h"

namespace wingman::topology {

enum class Shape { kChain, kStar, kTree, kV, kRandom };

/// "chain", "star", "tree", "v", "random"; empty for anything else.
std::optional<Shape> parse_shape(const std::string& s);

struct GenerateOptions {
  Shape shape = Shape::kChain;
  std::size_t n = 2;          ///< UAVs including the lead, 1..kMaxUavs
  std::size_t branching = 2;  ///< children per UAV for `tree` (>= 1)
  std::uint64_t seed = 1;     ///< for `random`: same seed, same file, on every platform
};

/// A valid topology as DOT text. The lead is `lead`; followers are `uav<k>`, k = 1..n-1,
/// zero-padded to a common width. Shapes:
///   chain  lead -> uav1 -> uav2 -> ...
///   star   lead -> every follower
///   tree   complete `branching`-ary tree, breadth-first numbering
///   v      two arms from the lead, alternating left (odd k) and right (even k)
///   random each follower's nominal leader drawn uniformly from the UAVs before it; about one in
///          three followers (from the third on) also gets a backup link to another earlier UAV
/// Throws std::invalid_argument for n outside 1..kMaxUavs or branching == 0.
std::string generate_dot(const GenerateOptions& options);

/// How to draw a formation (wingman topology render, and later figures coloured by error).
struct DrawOptions {
  std::string title;                      ///< graph label; empty: the formation's name
  std::vector<std::string> fill_colors;   ///< per UAV index (Graphviz colour), empty: default
  std::vector<std::string> extra_labels;  ///< per UAV index, a second label line
};

/// DOT text for Graphviz `dot`: lead drawn as a double octagon in gold, nominal edges solid and
/// black, backup edges dashed and grey with a "backup" label, depth shown by rank.
std::string draw_dot(const Formation& formation, const DrawOptions& options = {});

}  // namespace wingman::topology
