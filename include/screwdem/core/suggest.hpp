#pragma once
/// \file
/// "Did you mean ...?" suggestions for misspelt keys, choices, commands and material names, shared
/// by the case reader, `screwdem mesh` and `screwdem theory`. Closest match by optimal-string-
/// alignment distance (Damerau 1964: a transposition of two neighbouring letters counts as one
/// edit, so 'restitutoin' is one edit from 'restitution').

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace screwdem::core {

/// Optimal-string-alignment edit distance between a and b (case-sensitive).
std::size_t edit_distance(std::string_view a, std::string_view b);

/// The candidate closest to `word`, if it is close enough to be a plausible typo
/// (distance <= max(1, |word| / 3), or one is a prefix of the other and |word| >= 3).
std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates);

/// "'a', 'b', 'c'" — a quoted, comma-separated list for messages.
std::string quoted_list(const std::vector<std::string>& items);

/// "did you mean 'x'?" when a close match exists, else "valid <what>: 'a', 'b', ...".
std::string suggestion(std::string_view word, const std::vector<std::string>& candidates, std::string_view what);

}  // namespace screwdem::core
