#include "wingman/topology/generate.h"

#include <stdexcept>

namespace wingman::topology {
namespace {

/// SplitMix64 (Steele, Lea, Flood 2014): tiny, and identical on every platform and library,
/// unlike std::uniform_int_distribution.
class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
  }
  /// Uniform in [0, n), n > 0, without modulo bias (rejection).
  std::size_t below(std::size_t n) {
    const std::uint64_t m = static_cast<std::uint64_t>(n);
    const std::uint64_t limit = UINT64_MAX - UINT64_MAX % m;
    std::uint64_t x;
    do x = next();
    while (x >= limit);
    return static_cast<std::size_t>(x % m);
  }

 private:
  std::uint64_t s_;
};

std::string quote(const std::string& s) {
  std::string q = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') q += '\\';
    q += c;
  }
  return q + '"';
}

}  // namespace

std::optional<Shape> parse_shape(const std::string& s) {
  if (s == "chain") return Shape::kChain;
  if (s == "star") return Shape::kStar;
  if (s == "tree") return Shape::kTree;
  if (s == "v") return Shape::kV;
  if (s == "random") return Shape::kRandom;
  return std::nullopt;
}

std::string generate_dot(const GenerateOptions& o) {
  if (o.n < 1 || o.n > kMaxUavs)
    throw std::invalid_argument("--n " + std::to_string(o.n) + ": expected 1.." +
                                std::to_string(kMaxUavs) + " UAVs");
  if (o.branching < 1) throw std::invalid_argument("--branching 0: expected at least 1");
  const std::size_t width = std::max<std::size_t>(2, std::to_string(o.n - 1).size());
  auto name = [&](std::size_t k) {
    if (k == 0) return std::string("lead");
    std::string d = std::to_string(k);
    return "uav" + std::string(width - std::min(width, d.size()), '0') + d;
  };
  static const char* kShapes[] = {"chain", "star", "tree", "v", "random"};
  std::string dot = "// generated: wingman topology generate --shape " +
                    std::string(kShapes[static_cast<int>(o.shape)]) + " --n " +
                    std::to_string(o.n);
  if (o.shape == Shape::kTree) dot += " --branching " + std::to_string(o.branching);
  if (o.shape == Shape::kRandom) dot += " --seed " + std::to_string(o.seed);
  dot += "\ndigraph formation {\n  lead;\n";
  Rng rng(o.seed);
  for (std::size_t k = 1; k < o.n; ++k) {
    std::size_t parent = 0;
    switch (o.shape) {
      case Shape::kChain: parent = k - 1; break;
      case Shape::kStar: parent = 0; break;
      case Shape::kTree: parent = (k - 1) / o.branching; break;
      case Shape::kV: parent = k <= 2 ? 0 : k - 2; break;
      case Shape::kRandom: parent = rng.below(k); break;
    }
    std::optional<std::size_t> backup;
    if (o.shape == Shape::kRandom && k >= 2 && rng.below(3) == 0) {
      // Any earlier UAV other than the nominal leader: never in k's subtree (its descendants
      // all come later).
      std::size_t b = rng.below(k - 1);
      if (b >= parent) ++b;
      backup = b;
    }
    dot += "  " + name(parent) + " -> " + name(k);
    dot += backup ? " [role=nominal];\n  " + name(*backup) + " -> " + name(k) + " [role=backup];\n"
                  : ";\n";
  }
  return dot + "}\n";
}

std::string draw_dot(const Formation& f, const DrawOptions& o) {
  std::string dot = "digraph formation {\n";
  dot += "  graph [label=" + quote(o.title.empty() ? f.name() : o.title) +
         ", labelloc=t, fontname=\"Helvetica\", rankdir=TB, nodesep=0.3, ranksep=0.5];\n";
  dot += "  node [shape=ellipse, style=filled, fillcolor=\"#dbe9f6\", fontname=\"Helvetica\"];\n";
  dot += "  edge [fontname=\"Helvetica\", fontsize=9];\n";
  for (UavIndex i = 0; i < f.size(); ++i) {
    const Uav& u = f.uav(i);
    std::string label = u.id;
    if (i < o.extra_labels.size() && !o.extra_labels[i].empty()) label += "\n" + o.extra_labels[i];
    dot += "  " + quote(u.id) + " [label=" + quote(label);
    std::string fill = i < o.fill_colors.size() ? o.fill_colors[i] : std::string();
    if (i == f.lead()) {
      dot += ", shape=doubleoctagon, penwidth=2";
      if (fill.empty()) fill = "gold";
    }
    if (!fill.empty()) dot += ", fillcolor=" + quote(fill);
    dot += "];\n";
  }
  for (UavIndex i : f.topological_order()) {
    const Uav& u = f.uav(i);
    if (u.leader)
      dot += "  " + quote(f.uav(*u.leader).id) + " -> " + quote(u.id) +
             " [role=nominal, penwidth=1.6];\n";
    for (UavIndex b : u.backups)
      dot += "  " + quote(f.uav(b).id) + " -> " + quote(u.id) +
             " [role=backup, style=dashed, color=gray50, fontcolor=gray40, label=\"backup\", "
             "constraint=false];\n";
  }
  return dot + "}\n";
}

}  // namespace wingman::topology
