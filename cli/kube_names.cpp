#include "kube_names.h"

#include <fstream>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <stdexcept>

namespace wingman::cli::kube {
namespace fs = std::filesystem;
using Json = nlohmann::ordered_json;

/// A DNS label from `s`: lowercase, every character outside [a-z0-9-] as '-', no '-' at the ends.
std::string dns_label(const std::string& s) {
  std::string l;
  for (char c : s) {
    const char d = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    l += (std::isalnum(static_cast<unsigned char>(d)) ? d : '-');
  }
  const auto b = l.find_first_not_of('-'), e = l.find_last_not_of('-');
  return b == std::string::npos ? "" : l.substr(b, e - b + 1);
}

/// An object name (a DNS label: pod host names and Service names are), or a clear error.
std::string object_name(const std::string& name, const std::string& why) {
  if (name.size() > 63)
    throw std::invalid_argument("the object name '" + name + "' (" + why + ") is " +
                                std::to_string(name.size()) +
                                " characters long; Kubernetes allows 63: use a shorter --run or UAV id");
  return name;
}

/// A Kubernetes label value: at most 63 of [A-Za-z0-9_.-], alphanumeric at both ends.
std::string label_value(const std::string& v, const std::string& what) {
  static const std::regex ok("([A-Za-z0-9]([A-Za-z0-9_.-]*[A-Za-z0-9])?)?");
  if (v.size() > 63 || !std::regex_match(v, ok))
    throw std::invalid_argument(what + " '" + v + "' cannot be a Kubernetes label value (at most 63 of "
                                "A-Z a-z 0-9 _ . -, a letter or digit at both ends)");
  return v;
}

/// A resource quantity ("100m", "0.5", "128Mi", "1Gi"), or a clear error naming the option.
std::string quantity(const std::string& q, const std::string& option) {
  static const std::regex ok("([0-9]+(\\.[0-9]*)?|\\.[0-9]+)(m|k|M|G|T|P|E|Ki|Mi|Gi|Ti|Pi|Ei)?");
  if (!std::regex_match(q, ok))
    throw std::invalid_argument(option + " " + q + ": expected a Kubernetes quantity such as 100m, 0.5, 128Mi or 1Gi");
  return q;
}

std::string read_text(const fs::path& p, const std::string& what) {
  std::ifstream in(p, std::ios::binary);
  if (!in) throw std::invalid_argument(what + " " + p.string() + ": cannot read it");
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

/// Refuses text a ConfigMap's `data` cannot carry (it must be UTF-8).
void check_utf8(const std::string& s, const std::string& file) {
  try {
    (void)Json(s).dump();
  } catch (const Json::exception&) {
    throw std::invalid_argument(file + ": not UTF-8 text; a ConfigMap carries text only");
  }
}

std::string base64(const std::string& in) {
  static const char* t = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  std::size_t i = 0;
  for (; i + 2 < in.size(); i += 3) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8) |
                       static_cast<unsigned char>(in[i + 2]);
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], t[v & 63]};
  }
  if (i + 1 == in.size()) {
    const unsigned v = static_cast<unsigned char>(in[i]) << 16;
    out += {t[v >> 18], t[(v >> 12) & 63], '=', '='};
  } else if (i + 2 == in.size()) {
    const unsigned v = (static_cast<unsigned char>(in[i]) << 16) | (static_cast<unsigned char>(in[i + 1]) << 8);
    out += {t[v >> 18], t[(v >> 12) & 63], t[(v >> 6) & 63], '='};
  }
  return out;
}

/// The deepest folder holding both `a` and `b` (absolute, lexically normal paths).
fs::path common_folder(const fs::path& a, const fs::path& b) {
  fs::path common;
  for (auto ia = a.begin(), ib = b.begin(); ia != a.end() && ib != b.end() && *ia == *ib; ++ia, ++ib)
    common /= *ia;
  return common;
}

}  // namespace wingman::cli::kube
