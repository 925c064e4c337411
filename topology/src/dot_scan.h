// Bounded, non-recursive pre-scan of DOT text (internal header).
//
// Boost's read_graphviz is a recursive-descent parser whose lexer uses backtracking regular
// expressions and which builds every edge of `{a b c} -> {d e f}` products in memory. Before any
// text reaches it, this scan tokenizes the file once (O(size), constant stack), finds what it can
// with a line number (bad bytes, unterminated strings and comments, unbalanced braces, undirected
// graphs, nesting, size limits), and records the line of every node id and simple edge so that
// the validator's messages can name lines too.
#pragma once

#include <cstddef>
#include <map>
#include <string>
#include <string_view>
#include <unordered_map>
#include <utility>
#include <vector>

#include "wingman/topology/formation.h"

namespace wingman::topology::detail {

struct ScanResult {
  std::vector<Problem> problems;  ///< empty: safe to hand to Boost
  std::unordered_map<std::string, std::size_t> node_line;  ///< first mention of each node id
  /// Line of each occurrence of the edge `a -> b`, in file order (simple node-to-node edges).
  std::map<std::pair<std::string, std::string>, std::vector<std::size_t>> edge_lines;
  std::size_t lead_line = 0;  ///< line of the graph attribute `lead`
  /// Byte offsets of anonymous subgraphs' '{' (without the `subgraph` keyword). Boost 1.74's
  /// parser rejects those ("Wanted left brace to start subgraph"), although DOT allows them;
  /// the loader inserts the keyword before handing the text to Boost.
  std::vector<std::size_t> anonymous_braces;
};

ScanResult scan_dot(std::string_view text, const std::string& name);

}  // namespace wingman::topology::detail
