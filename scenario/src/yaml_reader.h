// Strict YAML reading with file:line messages (internal to wingman_scenario).
#pragma once

#include <yaml-cpp/yaml.h>

#include <initializer_list>
#include <string>
#include <vector>

#include "wingman/core/model.h"

namespace wingman::scenario::detail {

/// A node together with where it came from: file and dotted key path.
struct Where {
  const std::string* file;
  YAML::Node node;
  std::string path;

  /// "FILE:LINE: PATH: msg" as std::invalid_argument.
  [[noreturn]] void fail(const std::string& msg) const;
  std::size_t line() const;
  Where child(const std::string& key, const YAML::Node& n) const;
  Where item(std::size_t i, const YAML::Node& n) const;
};

/// A mapping whose keys must all be in `allowed` (no duplicates). A null node reads as empty.
class MapReader {
 public:
  MapReader(const Where& w, std::initializer_list<const char*> allowed);
  /// A mapping with free keys (e.g. UAV ids, channel names); duplicates still refused.
  explicit MapReader(const Where& w);
  bool has(const std::string& key) const;
  /// The child; fail()s "missing key" when absent and `required`.
  Where get(const std::string& key, bool required = false) const;
  std::vector<std::string> keys() const;  ///< in file order
  const Where& where() const { return w_; }

 private:
  Where w_;
  std::vector<std::string> keys_;
};

std::string scalar(const Where& w);
double number(const Where& w);
long long integer(const Where& w);
/// A value with an optional unit converted to `si` ("m/s", "rad", "rad/s", "s", "Hz", "1").
double quantity(const Where& w, const std::string& si);
/// A sequence of exactly units.size() quantities (`names` for the message).
core::VectorXd quantities(const Where& w, const std::vector<std::string>& units,
                          const std::vector<std::string>& names);
/// rows x cols from a sequence of sequences; when `square_shortcuts`, also a scalar (times I)
/// or a flat sequence of `rows` numbers (the diagonal).
core::MatrixXd matrix(const Where& w, Eigen::Index rows, Eigen::Index cols,
                      bool square_shortcuts);

}  // namespace wingman::scenario::detail
