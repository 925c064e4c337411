// The scenario side of wingman topology edit (internal header): a scenario file's `uavs:` kept
// in step with the topology being edited, by line edits of the YAML text that leave every other
// byte as it was.
//
// Only what the editor needs is read: the top-level `topology:` value and the keys of the
// top-level block mapping `uavs:` (a flow mapping `uavs: {...}` is refused).
#pragma once

#include <cstddef>
#include <optional>
#include <string>
#include <vector>

namespace wingman::web::detail {

/// The value of the top-level `topology:` key (quotes and a trailing comment removed), or empty.
std::optional<std::string> scenario_topology(const std::string& yaml);

/// The keys of the top-level `uavs:` block mapping, with their 1-based lines. Throws
/// std::invalid_argument naming `name` when `uavs:` is missing or not a block mapping.
struct UavKey {
  std::string id;  ///< unquoted ("*" for the wildcard entry)
  std::size_t line = 0;
};
std::vector<UavKey> scenario_uav_keys(const std::string& yaml, const std::string& name);

/// The text with the entry `uavs.<from>` renamed to `to` (its key only), and every mention of
/// `from` in the `events:` block (`switch: from`, `to: from`, `cut: a -> from`, ...) renamed.
std::string rename_in_scenario(const std::string& yaml, const std::string& from,
                               const std::string& to);

}  // namespace wingman::web::detail
