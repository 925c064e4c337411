// wingman/util/suggest.h: "did you mean ...?" for mistyped names (commands, options, keys).
#pragma once

#include <cstddef>
#include <string>
#include <string_view>
#include <vector>

namespace wingman::util {

/// Damerau-Levenshtein distance in its optimal-string-alignment form: the fewest insertions,
/// deletions, substitutions and swaps of two adjacent characters that turn `a` into `b` (no
/// substring edited twice). Bytes are compared as they are (case-sensitive). O(|a| |b|) time.
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidates `word` is most likely a typo of, at most `max` of them in the candidates'
/// order: those at the least edit distance if that is at most max(1, |word| / 3); else, for a
/// word of 3 characters or more, those it begins (an abbreviation: "topo" -> "topology"). Empty
/// when none is that close; `word` itself is never suggested.
std::vector<std::string> closest(std::string_view word, const std::vector<std::string>& candidates,
                                 std::size_t max = 3);

/// " (did you mean 'sim'?)", " (did you mean 'sim' or 'simulate'?)", or "" for no names.
std::string did_you_mean(const std::vector<std::string>& names);

}  // namespace wingman::util
