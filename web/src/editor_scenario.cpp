#include "editor_scenario.h"

#include <regex>
#include <stdexcept>

namespace wingman::web::detail {
namespace {

std::vector<std::string> lines_of(const std::string& s) {
  std::vector<std::string> out;
  std::size_t from = 0;
  while (from <= s.size()) {
    const auto nl = s.find('\n', from);
    if (nl == std::string::npos) {
      if (from < s.size()) out.push_back(s.substr(from));
      break;
    }
    out.push_back(s.substr(from, nl + 1 - from));  // with its '\n'
    from = nl + 1;
  }
  return out;
}

std::string join(const std::vector<std::string>& lines) {
  std::string s;
  for (const auto& l : lines) s += l;
  return s;
}

bool top_level(const std::string& l) {
  return !l.empty() && l[0] != ' ' && l[0] != '\t' && l[0] != '#' && l[0] != '\n' && l[0] != '\r';
}

/// [first, end) line indices of the block under the top-level key `key:` (empty: no such key);
/// `rest` is what follows the colon on the key's line.
bool block(const std::vector<std::string>& lines, const std::string& key, std::size_t& first,
           std::size_t& end, std::string& rest) {
  for (std::size_t i = 0; i < lines.size(); ++i) {
    if (lines[i].rfind(key + ":", 0) != 0) continue;
    rest = lines[i].substr(key.size() + 1);
    first = i + 1;
    end = first;
    while (end < lines.size() && !top_level(lines[end])) ++end;
    return true;
  }
  return false;
}

std::string unquote(std::string k) {
  if (k.size() >= 2 && (k.front() == '"' || k.front() == '\'') && k.back() == k.front())
    return k.substr(1, k.size() - 2);
  return k;
}

std::string regex_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (std::string("\\^$.|?*+()[]{}").find(c) != std::string::npos) out += '\\';
    out += c;
  }
  return out;
}

const std::regex& key_re() {
  static const std::regex re(R"(^( +)("[^"]*"|'[^']*'|[^\s:#"'][^\s:#]*)\s*:)");
  return re;
}

}  // namespace

std::optional<std::string> scenario_topology(const std::string& yaml) {
  static const std::regex re(R"(^topology:\s*("[^"]*"|'[^']*'|[^\s#]+))");
  for (const auto& l : lines_of(yaml)) {
    std::smatch m;
    if (std::regex_search(l, m, re)) return unquote(m[1]);
  }
  return std::nullopt;
}

std::vector<UavKey> scenario_uav_keys(const std::string& yaml, const std::string& name) {
  const auto lines = lines_of(yaml);
  std::size_t first = 0, end = 0;
  std::string rest;
  if (!block(lines, "uavs", first, end, rest))
    throw std::invalid_argument(name + ": no top-level 'uavs:'; expected one entry per UAV");
  const auto text = rest.substr(0, rest.find('#'));
  if (text.find_first_not_of(" \t\r\n") != std::string::npos)
    throw std::invalid_argument(name +
                                ": 'uavs:' is not a block mapping (one '  id:' line per "
                                "UAV); the editor keeps only that form in step");
  std::vector<UavKey> keys;
  std::size_t indent = 0;
  for (std::size_t i = first; i < end; ++i) {
    std::smatch m;
    if (!std::regex_search(lines[i], m, key_re())) continue;
    const std::size_t ind = static_cast<std::size_t>(m[1].length());
    if (indent == 0) indent = ind;
    if (ind == indent) keys.push_back(UavKey{unquote(m[2]), i + 1});
  }
  return keys;
}

std::string rename_in_scenario(const std::string& yaml, const std::string& from,
                               const std::string& to) {
  auto lines = lines_of(yaml);
  std::size_t first = 0, end = 0;
  std::string rest;
  if (block(lines, "uavs", first, end, rest)) {
    std::size_t indent = 0;
    for (std::size_t i = first; i < end; ++i) {
      std::smatch m;
      if (!std::regex_search(lines[i], m, key_re())) continue;
      const std::size_t ind = static_cast<std::size_t>(m[1].length());
      if (indent == 0) indent = ind;
      if (ind != indent || unquote(m[2]) != from) continue;
      const std::string k = m[2];
      const std::string q = k.front() == '"' || k.front() == '\'' ? std::string(1, k.front()) : "";
      lines[i].replace(static_cast<std::size_t>(m.position(2)), k.size(), q + to + q);
    }
  }
  if (block(lines, "events", first, end, rest)) {
    // A UAV id as a value: after ': ' or '-> ', before ',', '}', ' ->', a comment or the end.
    const std::regex mention("(: |-> )" + regex_escape(from) + "(?=\\s*(,|\\}|->|#|$))");
    for (std::size_t i = first; i < end; ++i) {
      std::string nl;
      std::string& l = lines[i];
      if (!l.empty() && l.back() == '\n') {
        nl = "\n";
        l.pop_back();
      }
      std::string rep = "$1";
      for (char c : to) rep += c == '$' ? std::string("$$") : std::string(1, c);
      l = std::regex_replace(l, mention, rep) + nl;
    }
  }
  return join(lines);
}

}  // namespace wingman::web::detail
