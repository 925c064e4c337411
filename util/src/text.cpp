#include "wingman/util/text.h"

#include <algorithm>

namespace wingman::util {

std::string abbreviated_list(const std::vector<std::string>& items, std::size_t most) {
  most = std::max<std::size_t>(most, 2);
  std::string out;
  const auto add = [&](const std::string& s) { out += (out.empty() ? "" : ", ") + s; };
  if (items.size() <= most) {
    for (const auto& s : items) add(s);
    return out;
  }
  for (std::size_t i = 0; i + 1 < most; ++i) add(items[i]);
  add("...");
  add(items.back());
  return out;
}

}  // namespace wingman::util
