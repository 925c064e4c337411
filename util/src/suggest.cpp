#include "wingman/util/suggest.h"

#include <algorithm>

namespace wingman::util {

std::size_t edit_distance(std::string_view a, std::string_view b) {
  const std::size_t n = a.size(), m = b.size();
  // Three rows of the (n + 1) x (m + 1) table: a swap looks two rows back.
  std::vector<std::size_t> two(m + 1), one(m + 1), cur(m + 1);
  for (std::size_t j = 0; j <= m; ++j) one[j] = j;
  for (std::size_t i = 1; i <= n; ++i) {
    cur[0] = i;
    for (std::size_t j = 1; j <= m; ++j) {
      const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
      cur[j] = std::min({one[j] + 1, cur[j - 1] + 1, one[j - 1] + cost});
      if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
        cur[j] = std::min(cur[j], two[j - 2] + 1);
    }
    std::swap(two, one);
    std::swap(one, cur);
  }
  return one[m];
}

std::vector<std::string> closest(std::string_view word, const std::vector<std::string>& candidates,
                                 std::size_t max) {
  const std::size_t threshold = std::max<std::size_t>(1, word.size() / 3);
  std::vector<std::pair<std::size_t, std::size_t>> near;  // distance, index
  std::vector<std::string> out;
  for (std::size_t k = 0; k < candidates.size(); ++k) {
    if (candidates[k] == word) continue;
    const std::size_t d = edit_distance(word, candidates[k]);
    if (d <= threshold) near.emplace_back(d, k);
  }
  std::stable_sort(near.begin(), near.end(),
                   [](const auto& x, const auto& y) { return x.first < y.first; });
  auto add = [&](const std::string& c) {
    if (out.size() < max && std::find(out.begin(), out.end(), c) == out.end()) out.push_back(c);
  };
  for (const auto& [d, k] : near)
    if (d == near.front().first) add(candidates[k]);
  if (out.empty() && word.size() >= 3)
    for (const auto& c : candidates)
      if (c.size() > word.size() && c.compare(0, word.size(), word) == 0) add(c);
  return out;
}

std::string did_you_mean(const std::vector<std::string>& names) {
  if (names.empty()) return "";
  std::string s = " (did you mean ";
  for (std::size_t k = 0; k < names.size(); ++k) {
    if (k) s += k + 1 == names.size() ? " or " : ", ";
    s += "'" + names[k] + "'";
  }
  return s + "?)";
}

}  // namespace wingman::util
