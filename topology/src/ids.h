// UAV id rules shared by the loader, validator and generator (internal header).
#pragma once

#include <optional>
#include <string>
#include <string_view>

namespace wingman::topology {

/// Why `id` is not a valid UAV id, or empty when it is (pattern, length, DOT keywords).
std::optional<std::string> id_problem(std::string_view id);

/// ASCII lower case.
std::string fold_case(std::string_view s);

/// `s` fit for a message: non-printable bytes escaped as \xNN, long text cut with its length.
std::string display_id(std::string_view s);

/// True for DOT keywords (node, edge, graph, digraph, subgraph, strict), in any letter case.
bool is_dot_keyword(std::string_view s);

}  // namespace wingman::topology
