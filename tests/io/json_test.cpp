#include <gtest/gtest.h>

#include <cfloat>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <sstream>

#include <unistd.h>

#include "screwdem/io/json.hpp"

using namespace screwdem::io;

TEST(Json, EscapesQuotesBackslashesAndControlCharacters) {
    // Expected text written by hand from RFC 8259 section 7.
    EXPECT_EQ(json_escape("a\"b"), "a\\\"b");
    EXPECT_EQ(json_escape("back\\slash"), "back\\\\slash");
    EXPECT_EQ(json_escape("l1\nl2\tx\r\b\f"), "l1\\nl2\\tx\\r\\b\\f");
    EXPECT_EQ(json_escape(std::string("\x01\x1f", 2)), "\\u0001\\u001f");
    EXPECT_EQ(json_escape(std::string("nul\0x", 5)), "nul\\u0000x");
    EXPECT_EQ(json_escape("\xc3\xa9t\xc3\xa9 / ok"), "\xc3\xa9t\xc3\xa9 / ok");  // UTF-8 passes through
}

TEST(Json, DoublesRoundTripBitForBit) {
    const double values[] = {0.1,
                             1.0 / 3.0,
                             2.0 / 3.0,
                             6.02214076e23,
                             1e-300,
                             DBL_MIN,
                             DBL_MAX,
                             4.9406564584124654e-324,
                             -0.0,
                             123456789.123456789,
                             std::nextafter(1.0, 2.0)};
    for (const double v : values) {
        const std::string text = json_number(v);
        const double back = std::strtod(text.c_str(), nullptr);
        EXPECT_EQ(std::memcmp(&v, &back, sizeof v), 0) << text;
    }
    EXPECT_EQ(json_number(0.5), "0.5");
    EXPECT_EQ(json_number(0.1), "0.10000000000000001");  // 17 significant digits
}

TEST(Json, OrderedNestedObjectWithIntegersArraysAndNonFinite) {
    JsonObject inner;
    inner.set("a", 1).set("b", "x\"y");
    JsonObject o;
    o.set("steps", 18446744073709551615ull)
        .set("negative", -9223372036854775807LL - 1)
        .set("ok", true)
        .set("nothing", JsonValue())
        .set("inner", inner)
        .set("bad", std::nan(""))
        .set("series", std::vector<double>{1.5, INFINITY, -INFINITY, 2.0})
        .set("empty", JsonObject());
    o.set("ok", false);  // replaced in place, order kept
    const std::string s = to_json(o, 0);
    EXPECT_EQ(s,
              "{\"steps\":18446744073709551615,\"negative\":-9223372036854775808,\"ok\":false,\"nothing\":null,"
              "\"inner\":{\"a\":1,\"b\":\"x\\\"y\"},\"bad\":null,\"bad_note\":\"non-finite value (nan) written as "
              "null\",\"series\":[1.5, null, null, 2],\"series_note\":\"non-finite entries at indices 1 (inf), "
              "2 (-inf) written as null\",\"empty\":{}}\n");
}

TEST(Json, FileIsWrittenAtomicallyAndParsesWithPython) {
    const auto dir = std::filesystem::temp_directory_path() / ("screwdem_json_" + std::to_string(::getpid()));
    std::filesystem::create_directories(dir);
    const std::string path = (dir / "summary.json").string();
    JsonObject o;
    o.set("name", "tab\there \"quoted\" \\ and \x02").set("x", 0.1).set("n", 3).set("nan", NAN);
    write_json_file(path, o);
    // No temporary file is left behind.
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1);
    // An independent parser (Python's json module) reads back the same values.
    if (std::filesystem::exists("/usr/bin/python3")) {
        const std::string script = (dir / "check.py").string();
        std::ofstream(script) << "import json, sys\n"
                                 "d = json.load(open(sys.argv[1]))\n"
                                 "ok = d['name'] == 'tab\\there \"quoted\" \\\\ and \\x02' and d['x'] == 0.1\n"
                                 "ok = ok and d['n'] == 3 and d['nan'] is None and 'nan_note' in d\n"
                                 "sys.exit(0 if ok else 1)\n";
        const std::string cmd = "/usr/bin/python3 " + script + " " + path;
        EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    }
    std::filesystem::remove_all(dir);
}
