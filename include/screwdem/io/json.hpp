#pragma once
/// \file
/// A small ordered JSON writer for summary.json and similar reports. Objects keep insertion order
/// (a reader sees keys in the order the run produced them). Doubles are written with 17 significant
/// digits ("%.17g"), which round-trips every IEEE-754 double exactly; integers are written exactly.
/// JSON has no NaN/Inf: a non-finite number is written as null and the enclosing object gets an
/// extra member "<key>_note" saying which value it was. With an indent, an object of at most two
/// members none of which is an object (a quantity {"value": 1.5, "unit": "s"}) is written on one line.

#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace screwdem::io {

class JsonObject;

/// One JSON value: null, bool, integer, double, string, array of numbers, or nested object.
class JsonValue {
public:
    /// null
    JsonValue() = default;
    /// true / false
    JsonValue(bool b) : v_(b) {}
    /// integer (written exactly)
    JsonValue(int i) : v_(std::int64_t{i}) {}
    /// integer (written exactly)
    JsonValue(long i) : v_(std::int64_t{i}) {}
    /// integer (written exactly)
    JsonValue(long long i) : v_(std::int64_t{i}) {}
    /// unsigned integer (written exactly)
    JsonValue(unsigned i) : v_(std::uint64_t{i}) {}
    /// unsigned integer (written exactly)
    JsonValue(unsigned long i) : v_(std::uint64_t{i}) {}
    /// unsigned integer (written exactly)
    JsonValue(unsigned long long i) : v_(std::uint64_t{i}) {}
    /// number (17 significant digits; NaN/Inf become null)
    JsonValue(double d) : v_(d) {}
    /// string (escaped on output)
    JsonValue(std::string s) : v_(std::move(s)) {}
    /// string (escaped on output)
    JsonValue(const char* s) : v_(std::string(s)) {}
    /// array of numbers
    JsonValue(std::vector<double> a) : v_(std::move(a)) {}
    /// nested object
    JsonValue(JsonObject o);

    /// The stored alternative (std::monostate for null).
    using Storage = std::variant<std::monostate, bool, std::int64_t, std::uint64_t, double, std::string,
                                 std::vector<double>, std::shared_ptr<JsonObject>>;
    /// Access for the writer.
    const Storage& storage() const { return v_; }

private:
    Storage v_;
};

/// An ordered key → value map; set() on an existing key replaces the value in place.
class JsonObject {
public:
    /// Sets key to value (appends when new, replaces in place when present); returns *this.
    JsonObject& set(std::string_view key, JsonValue value);
    /// Pointer to the value of key, or nullptr.
    const JsonValue* find(std::string_view key) const;
    /// Members in insertion order.
    const std::vector<std::pair<std::string, JsonValue>>& members() const { return members_; }

private:
    std::vector<std::pair<std::string, JsonValue>> members_;
};

/// Escapes a string for a JSON string literal (without the quotes): " \ and control characters;
/// bytes >= 0x80 (UTF-8) pass through unchanged.
std::string json_escape(std::string_view s);

/// Formats a finite double with "%.17g" (exact round trip).
std::string json_number(double d);

/// Serialises an object with the given indent (spaces per level), ending in a newline.
std::string to_json(const JsonObject& object, int indent = 2);

/// Writes to_json(object) to path atomically (temp + rename).
void write_json_file(const std::string& path, const JsonObject& object);

}  // namespace screwdem::io
