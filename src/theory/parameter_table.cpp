// key=value binding for theory parameters; see parameter_table.hpp.
#include "screwdem/theory/parameter_table.hpp"

#include "screwdem/core/error.hpp"
#include "screwdem/core/suggest.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <sstream>

namespace screwdem::theory {
namespace {

std::string show_real(double v) {
    std::ostringstream s;
    s.precision(10);
    s << v;
    return s.str();
}

bool parse_real(const std::string& t, double& v) {
    const char* b = t.data();
    const char* e = t.data() + t.size();
    auto [p, ec] = std::from_chars(b, e, v);
    return ec == std::errc() && p == e && std::isfinite(v);
}

}  // namespace

void ParameterTable::add_entry(const std::string& key, const std::string& unit, const std::string& description,
                               const std::string& expected, std::function<bool(const std::string&)> parse,
                               std::function<std::string()> show) {
    Entry e;
    e.info = {key, unit, description, show()};
    e.expected = expected;
    e.parse = std::move(parse);
    e.show = std::move(show);
    entries_.push_back(std::move(e));
}

void ParameterTable::add_real(const std::string& key, double& field, const std::string& unit,
                              const std::string& description, double min, double max) {
    std::string range;
    if (min > -1e300) range += " >= " + show_real(min);
    if (max < 1e300) range += (range.empty() ? " <= " : " and <= ") + show_real(max);
    add_entry(
        key, unit, description, "a number" + range + " [" + unit + "]",
        [&field, min, max](const std::string& v) {
            double x = 0.0;
            if (!parse_real(v, x) || x < min || x > max) return false;
            field = x;
            return true;
        },
        [&field]() { return show_real(field); });
}

void ParameterTable::add_integer(const std::string& key, int& field, const std::string& description, int min) {
    add_entry(
        key, "-", description, "an integer >= " + std::to_string(min),
        [&field, min](const std::string& v) {
            int x = 0;
            auto [p, ec] = std::from_chars(v.data(), v.data() + v.size(), x);
            if (ec != std::errc() || p != v.data() + v.size() || x < min) return false;
            field = x;
            return true;
        },
        [&field]() { return std::to_string(field); });
}

void ParameterTable::add_text(const std::string& key, std::string& field, const std::string& description) {
    add_entry(
        key, "text", description, "text",
        [&field](const std::string& v) {
            field = v;
            return true;
        },
        [&field]() { return field; });
}

std::string ParameterTable::key_list() const {
    std::string s;
    for (const auto& e : entries_) s += (s.empty() ? "" : ", ") + e.info.key;
    return s;
}

std::vector<TheoryParameterInfo> ParameterTable::info() const {
    std::vector<TheoryParameterInfo> v;
    for (const auto& e : entries_) {
        auto i = e.info;
        i.default_value = e.show();
        v.push_back(i);
    }
    return v;
}

void ParameterTable::set(const std::string& key, const std::string& value) {
    const SourceLocation where{"--set", 0, 0};
    for (auto& e : entries_) {
        if (e.info.key != key) continue;
        if (!e.parse(value))
            throw InputError(where, key, "cannot use value '" + value + "'",
                             "expected " + e.expected + " (" + e.info.description + ")");
        return;
    }
    std::vector<std::string> keys;
    for (const auto& e : entries_) keys.push_back(e.info.key);
    const std::string guess = core::closest_match(key, keys).value_or("");
    throw InputError(where, key, "unknown parameter",
                     (guess.empty() ? std::string() : "did you mean '" + guess + "'? ") + "valid keys: " + key_list());
}

}  // namespace screwdem::theory
