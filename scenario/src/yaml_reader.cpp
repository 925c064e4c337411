#include "yaml_reader.h"

#include <cmath>
#include <cstdlib>
#include <set>
#include <stdexcept>

namespace wingman::scenario::detail {
namespace {

struct Unit {
  const char* name;
  const char* si;
  double factor;
};
constexpr double kDeg = M_PI / 180.0;
constexpr Unit kUnits[] = {
    {"m/s", "m/s", 1.0},     {"km/h", "m/s", 1.0 / 3.6}, {"m", "m", 1.0},
    {"rad", "rad", 1.0},     {"deg", "rad", kDeg},       {"rad/s", "rad/s", 1.0},
    {"deg/s", "rad/s", kDeg}, {"s", "s", 1.0},           {"ms", "s", 1e-3},
    {"Hz", "Hz", 1.0},       {"1", "1", 1.0},
};

std::string units_for(const std::string& si) {
  std::string s;
  for (const auto& u : kUnits)
    if (si == u.si) s += std::string(s.empty() ? "" : " or ") + u.name;
  return s;
}

std::string join(const std::vector<std::string>& v, const char* sep = " ") {
  std::string s;
  for (const auto& x : v) s += (s.empty() ? "" : sep) + x;
  return s;
}

}  // namespace

std::size_t Where::line() const {
  const YAML::Mark m = node.Mark();
  return m.is_null() ? 0 : static_cast<std::size_t>(m.line) + 1;
}

void Where::fail(const std::string& msg) const {
  std::string s = *file;
  if (line() > 0) s += ":" + std::to_string(line());
  s += ": ";
  if (!path.empty()) s += path + ": ";
  throw std::invalid_argument(s + msg);
}

Where Where::child(const std::string& key, const YAML::Node& n) const {
  return Where{file, n, path.empty() ? key : path + "." + key};
}

Where Where::item(std::size_t i, const YAML::Node& n) const {
  return Where{file, n, path + "[" + std::to_string(i) + "]"};
}

MapReader::MapReader(const Where& w) : w_(w) {
  if (!w.node.IsDefined() || w.node.IsNull()) return;
  if (!w.node.IsMap()) w.fail("expected a mapping (key: value)");
  std::set<std::string> seen;
  for (auto it = w.node.begin(); it != w.node.end(); ++it) {
    if (!it->first.IsScalar()) w.child("?", it->first).fail("keys must be plain names");
    const std::string k = it->first.Scalar();
    if (!seen.insert(k).second) Where{w.file, it->first, w.path}.fail("duplicate key '" + k + "'");
    keys_.push_back(k);
  }
}

MapReader::MapReader(const Where& w, std::initializer_list<const char*> allowed) : MapReader(w) {
  for (const auto& k : keys_) {
    bool ok = false;
    for (const char* a : allowed) ok = ok || k == a;
    if (ok) continue;
    std::string expected;
    for (const char* a : allowed) expected += std::string(expected.empty() ? "" : ", ") + a;
    for (auto it = w.node.begin(); it != w.node.end(); ++it)
      if (it->first.Scalar() == k)
        Where{w.file, it->first, w.path}.fail("unknown key '" + k + "'; expected one of: " +
                                              expected);
  }
}

bool MapReader::has(const std::string& key) const {
  for (const auto& k : keys_)
    if (k == key) return true;
  return false;
}

Where MapReader::get(const std::string& key, bool required) const {
  if (!has(key)) {
    if (required) w_.fail("missing key '" + key + "'");
    return w_.child(key, YAML::Node(YAML::NodeType::Undefined));
  }
  return w_.child(key, w_.node[key]);
}

std::vector<std::string> MapReader::keys() const { return keys_; }

std::string scalar(const Where& w) {
  if (!w.node || !w.node.IsScalar()) w.fail("expected a single value");
  return w.node.Scalar();
}

namespace {
/// Parses a leading finite number; returns the rest (trimmed).
double leading_number(const Where& w, const std::string& s, std::string& rest) {
  const char* begin = s.c_str();
  char* end = nullptr;
  const double v = std::strtod(begin, &end);
  if (end == begin) w.fail("expected a number, got '" + s + "'");
  if (!std::isfinite(v)) w.fail("expected a finite number, got '" + s + "'");
  rest.assign(end);
  const auto a = rest.find_first_not_of(" \t");
  rest = a == std::string::npos ? std::string() : rest.substr(a);
  return v;
}
}  // namespace

double number(const Where& w) {
  std::string rest;
  const double v = leading_number(w, scalar(w), rest);
  if (!rest.empty()) w.fail("expected a plain number, got '" + scalar(w) + "'");
  return v;
}

long long integer(const Where& w) {
  const double v = number(w);
  if (v != std::floor(v) || std::fabs(v) > 1e15) w.fail("expected a whole number");
  return static_cast<long long>(v);
}

double quantity(const Where& w, const std::string& si) {
  std::string unit;
  const double v = leading_number(w, scalar(w), unit);
  if (unit.empty()) return v;  // SI
  for (const auto& u : kUnits) {
    if (unit != u.name) continue;
    if (si != u.si)
      w.fail("unit '" + unit + "' does not fit here; expected a value in " + units_for(si) +
             (si == "1" ? " (dimensionless)" : ""));
    return v * u.factor;
  }
  std::string known;
  for (const auto& u : kUnits) known += std::string(known.empty() ? "" : ", ") + u.name;
  w.fail("unknown unit '" + unit + "'; known units: " + known);
}

core::VectorXd quantities(const Where& w, const std::vector<std::string>& units,
                          const std::vector<std::string>& names) {
  const std::size_t n = units.size();
  if (!w.node || !w.node.IsSequence() || w.node.size() != n)
    w.fail("expected a list of " + std::to_string(n) + " values (" + join(names) + ")" +
           (w.node && w.node.IsSequence() ? ", got " + std::to_string(w.node.size()) : ""));
  core::VectorXd v(static_cast<Eigen::Index>(n));
  for (std::size_t i = 0; i < n; ++i)
    v[static_cast<Eigen::Index>(i)] = quantity(w.item(i, w.node[i]), units[i]);
  return v;
}

core::MatrixXd matrix(const Where& w, Eigen::Index rows, Eigen::Index cols,
                      bool square_shortcuts) {
  const std::string shape = std::to_string(rows) + "x" + std::to_string(cols);
  if (square_shortcuts && rows == cols && w.node && w.node.IsScalar())
    return number(w) * core::MatrixXd::Identity(rows, cols);
  if (!w.node || !w.node.IsSequence())
    w.fail("expected a " + shape + " matrix (a list of rows)" +
           (square_shortcuts ? ", a list of the diagonal, or a number (times identity)" : ""));
  const auto r = static_cast<Eigen::Index>(w.node.size());
  if (square_shortcuts && rows == cols && r == rows && r > 0 && w.node[0].IsScalar()) {
    core::MatrixXd m = core::MatrixXd::Zero(rows, cols);
    for (Eigen::Index i = 0; i < rows; ++i)
      m(i, i) = number(w.item(static_cast<std::size_t>(i), w.node[static_cast<std::size_t>(i)]));
    return m;
  }
  if (r != rows) w.fail("expected a " + shape + " matrix, got " + std::to_string(r) + " rows");
  core::MatrixXd m(rows, cols);
  for (Eigen::Index i = 0; i < rows; ++i) {
    const Where row = w.item(static_cast<std::size_t>(i), w.node[static_cast<std::size_t>(i)]);
    if (!row.node.IsSequence() || static_cast<Eigen::Index>(row.node.size()) != cols)
      row.fail("expected a row of " + std::to_string(cols) + " numbers (matrix " + shape + ")");
    for (Eigen::Index j = 0; j < cols; ++j)
      m(i, j) = number(row.item(static_cast<std::size_t>(j), row.node[static_cast<std::size_t>(j)]));
  }
  return m;
}

}  // namespace wingman::scenario::detail
