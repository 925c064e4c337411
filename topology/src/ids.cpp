#include "ids.h"

#include <array>
#include <cstdio>

#include "wingman/topology/formation.h"

namespace wingman::topology {

std::string fold_case(std::string_view s) {
  std::string f(s);
  for (char& c : f)
    if (c >= 'A' && c <= 'Z') c = static_cast<char>(c - 'A' + 'a');
  return f;
}

bool is_dot_keyword(std::string_view s) {
  static constexpr std::array<std::string_view, 6> kKeywords = {"node",     "edge",    "graph",
                                                                "digraph",  "subgraph", "strict"};
  if (s.size() > 8) return false;
  const std::string f = fold_case(s);
  for (auto k : kKeywords)
    if (f == k) return true;
  return false;
}

std::string display_id(std::string_view s) {
  constexpr std::size_t kShown = 40;
  std::string out;
  for (std::size_t i = 0; i < s.size() && i < kShown; ++i) {
    const auto c = static_cast<unsigned char>(s[i]);
    if (c >= 0x20 && c < 0x7f && c != '\\') {
      out += static_cast<char>(c);
    } else {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", c);
      out += buf;
    }
  }
  if (s.size() > kShown) out += "... (" + std::to_string(s.size()) + " bytes)";
  return out;
}

std::optional<std::string> id_problem(std::string_view id) {
  auto expected = [&]() {
    return "UAV id '" + display_id(id) + "': expected " + kIdPattern + " of at most " +
           std::to_string(kMaxIdLength) + " characters (ids name DDS topics and files)";
  };
  if (id.empty() || id.size() > kMaxIdLength) return expected();
  auto alpha = [](char c) { return (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z'); };
  if (!alpha(id[0])) return expected();
  for (char c : id)
    if (!alpha(c) && !(c >= '0' && c <= '9') && c != '_') return expected();
  if (is_dot_keyword(id))
    return "UAV id '" + std::string(id) + "': a DOT keyword cannot be a UAV id";
  return std::nullopt;
}

}  // namespace wingman::topology
