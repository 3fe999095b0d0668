// Did-you-mean helpers shared by the case reader, `screwdem mesh` and `screwdem theory`.
#include "screwdem/core/suggest.hpp"

#include <gtest/gtest.h>

namespace screwdem::core {
namespace {

TEST(EditDistance, TextbookValues) {
    // Levenshtein's classic example: kitten -> sitten -> sittin -> sitting.
    EXPECT_EQ(edit_distance("kitten", "sitting"), 3u);
    EXPECT_EQ(edit_distance("", "abc"), 3u);
    EXPECT_EQ(edit_distance("abc", "abc"), 0u);
    // A transposition of neighbours is one edit (Damerau 1964) ...
    EXPECT_EQ(edit_distance("restitutoin", "restitution"), 1u);
    // ... but optimal string alignment edits no substring twice: "ca" -> "abc" is 3, not the
    // unrestricted Damerau-Levenshtein 2 (ca -> ac -> abc).
    EXPECT_EQ(edit_distance("ca", "abc"), 3u);
}

TEST(ClosestMatch, TypoTruncationAndNoMatch) {
    const std::vector<std::string> keys{"restitution", "friction", "rolling_friction"};
    EXPECT_EQ(closest_match("restitutoin", keys).value_or(""), "restitution");
    EXPECT_EQ(closest_match("frction", keys).value_or(""), "friction");
    EXPECT_EQ(closest_match("rest", keys).value_or(""), "restitution");  // a prefix
    EXPECT_FALSE(closest_match("density", keys).has_value());
    EXPECT_FALSE(closest_match("x", {}).has_value());
}

TEST(Suggestion, NamesTheMatchOrListsTheChoices) {
    EXPECT_EQ(suggestion("glas", {"glass", "steel"}, "materials"), "did you mean 'glass'?");
    EXPECT_EQ(suggestion("copper", {"glass", "steel"}, "materials"), "valid materials: 'glass', 'steel'");
}

}  // namespace
}  // namespace screwdem::core
