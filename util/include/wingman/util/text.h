// wingman/util/text.h: lists of names in messages, short enough to read at any formation size.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace wingman::util {

/// `items` joined by ", " when there are at most `most` of them; otherwise the first most - 1,
/// "...", and the last: "uav092, uav093, uav094, ..., uav184" (a 500-UAV formation's message is
/// a line, not a page). `most` below 2 counts as 2.
std::string abbreviated_list(const std::vector<std::string>& items, std::size_t most = 8);

}  // namespace wingman::util
