#include "yaml.h"

#include <iomanip>
#include <regex>
#include <set>
#include <sstream>

namespace wingman::cli {

using Json = nlohmann::ordered_json;

namespace {

std::string spaces(int n) { return std::string(static_cast<std::size_t>(n), ' '); }

/// A mapping key: plain when it cannot be read as anything but a string, else double-quoted.
std::string yaml_key(const std::string& k) {
  static const std::regex plain("[A-Za-z_][A-Za-z0-9_./-]*");
  static const std::set<std::string> words = {"true", "false", "null", "yes", "no", "on", "off", "y", "n"};
  std::string lower;
  for (char c : k) lower += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  if (std::regex_match(k, plain) && !words.count(lower)) return k;
  return Json(k).dump();
}

/// A literal block (`|`) for a multi-line string YAML keeps byte for byte; false when only a
/// double-quoted scalar can (control characters, CR, Unicode line separators).
bool literal_ok(const std::string& s) {
  if (s.find('\n') == std::string::npos) return false;
  for (char ch : s) {
    const auto c = static_cast<unsigned char>(ch);
    if ((c < 0x20 && c != '\n' && c != '\t') || c == 0x7f) return false;
  }
  for (const char* bad : {"\xc2\x85", "\xe2\x80\xa8", "\xe2\x80\xa9", "\xef\xbb\xbf"})
    if (s.find(bad) != std::string::npos) return false;
  return true;
}

/// A scalar after "key:" or "-" (with its leading space) and its line end; `ind` is the
/// indentation of the key or dash.
std::string yaml_scalar(const Json& v, int ind) {
  if (!v.is_string()) return " " + v.dump() + "\n";
  const std::string& s = v.get_ref<const std::string&>();
  if (!literal_ok(s)) return " " + v.dump() + "\n";
  std::size_t trailing = 0;
  while (trailing < s.size() && s[s.size() - 1 - trailing] == '\n') ++trailing;
  const std::string body = s.substr(0, s.size() - trailing);
  const std::size_t first = body.find_first_not_of('\n');
  const bool indicator = first != std::string::npos && (body[first] == ' ' || body[first] == '\t');
  std::string out = " |" + std::string(indicator ? "2" : "") + (trailing == 0 ? "-" : trailing == 1 ? "" : "+") + "\n";
  std::istringstream lines(body);
  for (std::string line; std::getline(lines, line);) out += (line.empty() ? "" : spaces(ind + 2) + line) + "\n";
  for (std::size_t i = 1; i < trailing; ++i) out += "\n";
  return out;
}

void yaml_value(const Json& v, int ind, std::string& out);

void yaml_map(const Json& m, int ind, std::string& out) {
  for (const auto& [k, v] : m.items()) {
    out += spaces(ind) + yaml_key(k) + ":";
    yaml_value(v, ind, out);
  }
}

void yaml_seq(const Json& a, int ind, std::string& out) {
  for (const auto& item : a) {
    if (item.is_object() && !item.empty()) {
      std::string m;
      yaml_map(item, ind + 2, m);
      out += spaces(ind) + "- " + m.substr(static_cast<std::size_t>(ind + 2));
    } else if (item.is_array() && !item.empty()) {
      out += spaces(ind) + "-\n";
      yaml_seq(item, ind + 2, out);
    } else {
      out += spaces(ind) + "-" + yaml_scalar(item, ind);
    }
  }
}

/// What follows "key:" at indentation `ind`.
void yaml_value(const Json& v, int ind, std::string& out) {
  if (v.is_object() && !v.empty()) {
    out += "\n";
    yaml_map(v, ind + 2, out);
  } else if (v.is_array() && !v.empty() &&
             std::all_of(v.begin(), v.end(), [](const Json& x) { return x.is_primitive() && !(x.is_string() && literal_ok(x)); })) {
    std::string flow;  // a list of scalars on one line: commands read as they are typed
    for (const auto& x : v) flow += (flow.empty() ? "" : ", ") + x.dump();
    out += " [" + flow + "]\n";
  } else if (v.is_array() && !v.empty()) {
    out += "\n";
    yaml_seq(v, ind + 2, out);
  } else if (v.is_object()) {
    out += " {}\n";
  } else if (v.is_array()) {
    out += " []\n";
  } else {
    out += yaml_scalar(v, ind);
  }
}

}  // namespace

std::string to_yaml(const Json& object) {
  std::string out;
  yaml_map(object, 0, out);
  return out;
}

}  // namespace wingman::cli
