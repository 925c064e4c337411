// wingman/topology/dot_document.h: a topology file as an editable document (wingman topology
// edit).
//
// The text is the document: every edit splices the few bytes it concerns (a token renamed, a
// statement added before the closing brace, a statement deleted or split) and leaves every other
// byte as it was, comments, spacing, graph and drawing attributes included. The structure (UAVs,
// edges, roles, which statement wrote what) is derived again from the new text after each edit,
// so an unchanged document is byte-identical to the text it was made from, and an edit that would
// make text the document cannot read again is refused instead of applied.
//
// Whether the formation is valid is decided by the loader itself (parse_topology, the code of
// `wingman topology check`): check() runs it on the text and tells which UAVs and edges each
// problem names.
//
// Error policy: the constructor throws TopologyError when the text is not DOT the loader's
// pre-scan accepts or uses a construct the document does not model (it names the line). Every
// edit throws EditError (a std::invalid_argument) with a message naming the UAV or edge, and then
// leaves the document unchanged.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "wingman/topology/formation.h"

namespace wingman::topology {

/// An edit that cannot be applied: unknown UAV or edge, an id that is not valid, an edge that
/// exists already, or text the document could not read back. The document is unchanged.
class EditError : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The role an edge's attributes give it: role=nominal, role=backup, or unmarked.
enum class Role { kUnmarked, kNominal, kBackup };

/// "nominal", "backup", "" (unmarked).
const char* role_name(Role r);

/// One problem of check(), with the UAVs and edges it names (from the checker's message, and
/// failing that from the statement on its line).
struct LocatedProblem {
  Problem problem;
  std::vector<std::string> uavs;
  std::vector<std::pair<std::string, std::string>> edges;  ///< (from, to)
};

class DotDocument {
 public:
  struct Node {
    std::string id;
    std::size_t line = 0;  ///< first mention
  };
  struct Edge {
    std::string from, to;
    Role role = Role::kUnmarked;  ///< from the edge's own attributes or an `edge [...]` default
    bool nominal = false;  ///< the loader's rule: marked nominal, or the one unmarked in-edge
    std::size_t line = 0;  ///< line of its target's mention in the statement
  };

  /// Reads `text` (at most kMaxFileBytes); `name` is used in messages (usually the path).
  DotDocument(std::string text, std::string name);

  const std::string& text() const { return text_; }
  const std::string& name() const { return name_; }
  /// UAVs in order of first mention (the loader's order).
  const std::vector<Node>& nodes() const { return nodes_; }
  /// Edges in file order, every edge of a statement such as `a -> {b c}` listed.
  const std::vector<Edge>& edges() const { return edges_; }
  bool has_node(std::string_view id) const;
  bool has_edge(std::string_view from, std::string_view to) const;

  /// The loader's verdict on the text: empty when `wingman topology check` accepts it.
  std::vector<LocatedProblem> check() const;

  /// Adds a UAV `id` (a statement `id;` before the closing brace). Throws EditError for an id
  /// that is not valid (kIdPattern) or is taken.
  void add_uav(const std::string& id);
  /// Removes the UAV, every edge to or from it and every mention of it.
  void remove_uav(const std::string& id);
  /// Renames every mention of the UAV (and the graph attribute lead when it names it).
  void rename_uav(const std::string& id, const std::string& to);
  /// Adds `from -> to` (with [role=...] unless unmarked). Both UAVs must exist.
  void add_edge(const std::string& from, const std::string& to, Role role = Role::kUnmarked);
  /// Removes `from -> to`. A statement that writes other edges too is split; a UAV whose only
  /// mention it was stays, as a statement of its own.
  void remove_edge(const std::string& from, const std::string& to);
  /// Moves the edge `from -> to` to `new_from -> new_to`, keeping its attributes.
  void retarget_edge(const std::string& from, const std::string& to, const std::string& new_from,
                     const std::string& new_to);
  /// Sets the edge's role attribute (kUnmarked removes it).
  void set_role(const std::string& from, const std::string& to, Role role);

  struct Impl;  ///< the parsed statements (dot_document.cpp)

 private:
  void reparse();
  /// Replaces the text (and re-reads it); on failure restores the old text and throws EditError.
  void commit(std::string text, const std::string& what);

  std::string text_, name_;
  std::vector<Node> nodes_;
  std::vector<Edge> edges_;
  std::shared_ptr<const Impl> impl_;
};

}  // namespace wingman::topology
