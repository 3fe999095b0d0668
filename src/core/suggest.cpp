#include "screwdem/core/suggest.hpp"

#include <algorithm>

namespace screwdem::core {

std::size_t edit_distance(std::string_view a, std::string_view b) {
    // Optimal string alignment (restricted Damerau-Levenshtein), three rolling rows.
    const std::size_t n = a.size(), m = b.size();
    std::vector<std::size_t> prev2(m + 1), prev(m + 1), cur(m + 1);
    for (std::size_t j = 0; j <= m; ++j) prev[j] = j;
    for (std::size_t i = 1; i <= n; ++i) {
        cur[0] = i;
        for (std::size_t j = 1; j <= m; ++j) {
            const std::size_t cost = a[i - 1] == b[j - 1] ? 0 : 1;
            cur[j] = std::min({prev[j] + 1, cur[j - 1] + 1, prev[j - 1] + cost});
            if (i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1])
                cur[j] = std::min(cur[j], prev2[j - 2] + 1);
        }
        std::swap(prev2, prev);
        std::swap(prev, cur);
    }
    return prev[m];
}

std::optional<std::string> closest_match(std::string_view word, const std::vector<std::string>& candidates) {
    std::optional<std::string> best;
    std::size_t best_distance = 0;
    for (const auto& c : candidates) {
        const std::size_t d = edit_distance(word, c);
        if (!best || d < best_distance) {
            best = c;
            best_distance = d;
        }
    }
    if (!best) return std::nullopt;
    const std::size_t limit = std::max<std::size_t>(1, word.size() / 3);
    if (best_distance <= limit) return best;
    // A truncated or over-long word ('rest' for 'restitution', 'radius_m' for 'radius').
    for (const auto& c : candidates)
        if (word.size() >= 3 && (c.starts_with(word) || word.starts_with(c))) return c;
    return std::nullopt;
}

std::string quoted_list(const std::vector<std::string>& items) {
    std::string s;
    for (std::size_t i = 0; i < items.size(); ++i) {
        if (i > 0) s += ", ";
        s += "'" + items[i] + "'";
    }
    return s;
}

std::string suggestion(std::string_view word, const std::vector<std::string>& candidates, std::string_view what) {
    if (auto m = closest_match(word, candidates)) return "did you mean '" + *m + "'?";
    return "valid " + std::string(what) + ": " + quoted_list(candidates);
}

}  // namespace screwdem::core
