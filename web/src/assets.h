// The dashboard's files, embedded into the library at build time (web/CMakeLists.txt).
#pragma once

#include <string_view>
#include <vector>

namespace wingman::web::detail {

struct Asset {
  std::string_view path;  ///< URL path, e.g. "/app.js"
  std::string_view type;  ///< Content-Type
  const char* begin;
  const char* end;
  std::string_view data() const { return {begin, static_cast<std::size_t>(end - begin)}; }
};

/// Every embedded file (generated: assets_data.cpp).
const std::vector<Asset>& assets();
/// The file served at `path`, or nullptr.
const Asset* find_asset(std::string_view path);

}  // namespace wingman::web::detail
