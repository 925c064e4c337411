// wingman/topology/formation.h: the directed formation graph of a wingman run.
//
// A topology file is a Graphviz DOT `digraph`. Nodes are UAVs; an edge `a -> b` means "b receives
// from a". Every follower tracks exactly one *nominal leader* with its controller (paper, section
// 3.2); other in-edges are *backup* links, kept for fault handling. See topology/README.md for the
// file format and every rule enforced here.
//
// Error policy (project-wide): invalid input throws TopologyError (a std::invalid_argument) that
// carries *every* problem found, each naming the file, the line where known, the node or edge and
// what was expected. Nothing here prints or logs.
#pragma once

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace wingman::topology {

/// Limits that bound time and memory on any input (see topology/README.md).
inline constexpr std::size_t kMaxUavs = 1000;             ///< UAVs per formation
inline constexpr std::size_t kMaxIdLength = 32;           ///< characters in a UAV id
inline constexpr std::size_t kMaxFileBytes = 4u << 20;    ///< topology file size [bytes]
inline constexpr std::size_t kMaxTokenBytes = 4096;       ///< one DOT token (id, string) [bytes]
inline constexpr std::size_t kMaxNesting = 64;            ///< nested `{ }` (subgraphs)
inline constexpr std::size_t kMaxEdges = 65536;           ///< edges after subgraph expansion
inline constexpr std::size_t kMaxProblems = 50;           ///< problems reported before giving up

/// A UAV id must match this pattern (ASCII; safe in DDS topic names and file names) and be at most
/// kMaxIdLength characters. DOT keywords (node, edge, graph, digraph, subgraph, strict; any case)
/// are refused, and two ids may not differ only in letter case.
inline constexpr const char* kIdPattern = "[A-Za-z][A-Za-z0-9_]*";

/// One problem in a topology file. `line` is 1-based, 0 when the parser does not know it.
struct Problem {
  std::string file;
  std::size_t line = 0;
  std::string message;  ///< names the node or edge and what was expected

  /// "file:line: message" (or "file: message" when the line is unknown).
  std::string to_string() const;
};

/// Invalid topology: every problem found, in file order where lines are known.
class TopologyError : public std::invalid_argument {
 public:
  explicit TopologyError(std::vector<Problem> problems);
  const std::vector<Problem>& problems() const { return problems_; }

 private:
  std::vector<Problem> problems_;
};

/// Index of a UAV inside a Formation: 0..size()-1, in order of first appearance in the file.
using UavIndex = std::size_t;

/// One UAV of a validated formation.
struct Uav {
  std::string id;
  std::size_t line = 0;                  ///< line of its first mention in the file (0: unknown)
  std::optional<UavIndex> leader;        ///< nominal leader; empty only for the lead
  std::vector<UavIndex> backups;         ///< backup leaders, in file order
  std::vector<UavIndex> children;        ///< UAVs whose nominal leader this is, in file order
  std::size_t depth = 0;                 ///< nominal hops to the lead (lead: 0)
  std::size_t subtree_size = 1;          ///< this UAV plus all its nominal descendants
};

/// A validated formation graph: exactly one lead; nominal edges form a tree rooted at it.
class Formation {
 public:
  /// Builds and validates from explicit data (used by the loader and the generator).
  /// `edges` are (source, target, is_nominal) by id; with one in-edge, is_nominal may be empty.
  /// Throws TopologyError (file name `name`) listing every rule broken.
  struct EdgeSpec {
    std::string from, to;
    std::optional<bool> nominal;  ///< role=nominal (true), role=backup (false), unmarked (empty)
    std::size_t line = 0;
  };
  static Formation build(std::string name, std::vector<std::string> ids,
                         std::vector<std::size_t> id_lines, std::vector<EdgeSpec> edges,
                         std::optional<std::string> declared_lead = std::nullopt,
                         std::size_t declared_lead_line = 0);

  const std::string& name() const { return name_; }
  std::size_t size() const { return uavs_.size(); }
  const std::vector<Uav>& uavs() const { return uavs_; }
  const Uav& uav(UavIndex i) const { return uavs_.at(i); }
  UavIndex lead() const { return lead_; }
  /// Largest depth of any UAV (0 for a lone lead).
  std::size_t depth() const { return depth_; }
  /// Index of the UAV with this id, or empty.
  std::optional<UavIndex> find(std::string_view id) const;
  /// Leaders before followers: breadth first from the lead, children in file order.
  const std::vector<UavIndex>& topological_order() const { return order_; }
  /// From `i` up to the lead, both included (lead's path is just {lead}).
  std::vector<UavIndex> path_to_lead(UavIndex i) const;
  /// Number of backup edges.
  std::size_t backup_count() const;

 private:
  std::string name_;
  std::vector<Uav> uavs_;
  UavIndex lead_ = 0;
  std::size_t depth_ = 0;
  std::vector<UavIndex> order_;
};

/// Parses DOT text with boost::read_graphviz (after a bounded, non-recursive pre-scan that guards
/// Boost's recursive parser) and validates it. `name` is used in messages (usually the path).
/// Throws TopologyError. Never recurses deeper than kMaxNesting; memory is O(text size).
Formation parse_topology(std::string_view text, const std::string& name);

/// Reads and parses a file. A missing or unreadable file, or one over kMaxFileBytes, is a
/// TopologyError naming it.
Formation load_topology(const std::string& path);

}  // namespace wingman::topology
