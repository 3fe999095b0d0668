// Integers a key cannot hold are refused naming the key and the valid range: an integer beyond
// +-2^53 in a number key (a double cannot hold it; toml++ gives no double at all and it used to
// read as 0). (Generator integers: tests/geometry/mesh_command_test.cpp.)
#include <gtest/gtest.h>

#include <string>

#include "screwdem/scene/load_case.hpp"
#include "scene_test_cases.hpp"

namespace screwdem::scene {
namespace {

/// The minimal case with line 6 (youngs_modulus) followed by `line`.
std::string with_material_line(const std::string& line) {
    std::string s = test_cases::minimal_case;
    const auto at = s.find("youngs_modulus = 1e7\n") + std::string("youngs_modulus = 1e7\n").size();
    return s.insert(at, line + "\n");
}

/// The message of the InputError that loading `text` throws ("" when it loads).
std::string load_error(const std::string& text, std::string* key = nullptr) {
    try {
        load_case_from_string(text, "limits.toml");
    } catch (const InputError& e) {
        if (key) *key = e.key();
        return e.what();
    }
    return "";
}

}  // namespace

TEST(Limits, IntegerBeyond2To53InANumberKeyIsRefusedNamingKeyAndRange) {
    std::string key;
    const std::string e = load_error(with_material_line("poisson_ratio = -9223372036854775808"), &key);
    ASSERT_FALSE(e.empty()) << "poisson_ratio = -2^63 was accepted (it reads as 0)";
    EXPECT_EQ(key, "materials.0.poisson_ratio");
    EXPECT_NE(e.find("limits.toml:7"), std::string::npos) << e;
    EXPECT_NE(e.find("2^53"), std::string::npos) << e;
    const std::string above = load_error(with_material_line("poisson_ratio = 9007199254740993"));
    EXPECT_NE(above.find("2^53"), std::string::npos) << "2^53 + 1 not refused as out of range: " << above;
    // 2^53 itself is exact: it is read, and then the range check of Poisson's ratio judges it.
    EXPECT_EQ(load_error(with_material_line("poisson_ratio = 0")), "");
    const std::string exact = load_error(with_material_line("poisson_ratio = 9007199254740992"));
    EXPECT_EQ(exact.find("2^53"), std::string::npos) << exact;
    EXPECT_NE(exact.find("(-1, 0.5)"), std::string::npos) << exact;
}

TEST(Limits, IntegerBeyond2To53InAVectorIsRefused) {
    std::string s = test_cases::minimal_case;
    s.replace(s.find("hi = [0.1, 0.1, 0.1]"), 20, "hi = [0.1, 0.1, 9223372036854775807]");
    std::string key;
    const std::string e = load_error(s, &key);
    EXPECT_EQ(key, "domain.hi") << e;
    EXPECT_NE(e.find("2^53"), std::string::npos) << e;
}

}  // namespace screwdem::scene

namespace screwdem::scene {

TEST(Limits, GravityAbove1e4gIsRefusedWithTheNumber) {
    std::string s = test_cases::minimal_case;
    s.replace(s.find("hi = [0.1, 0.1, 0.1]\n"), 21, "hi = [0.1, 0.1, 0.1]\ngravity = [0.0, 0.0, -9.81e5]\n");
    std::string key;
    const std::string e = load_error(s, &key);
    EXPECT_EQ(key, "domain.gravity") << e;
    EXPECT_NE(e.find("981000"), std::string::npos) << e;
    EXPECT_NE(e.find("100034 g"), std::string::npos) << e;  // 9.81e5 / 9.80665
    // 10^3 g (a centrifuge) still loads.
    s = test_cases::minimal_case;
    s.replace(s.find("hi = [0.1, 0.1, 0.1]\n"), 21, "hi = [0.1, 0.1, 0.1]\ngravity = [0.0, 0.0, -9810.0]\n");
    EXPECT_EQ(load_error(s), "");
}

}  // namespace screwdem::scene
