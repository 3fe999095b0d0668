#include "screwdem/io/json.hpp"

#include <cmath>
#include <cstdio>

#include "screwdem/io/atomic_file.hpp"

namespace screwdem::io {

JsonValue::JsonValue(JsonObject o) : v_(std::make_shared<JsonObject>(std::move(o))) {}

JsonObject& JsonObject::set(std::string_view key, JsonValue value) {
    for (auto& [k, v] : members_) {
        if (k == key) {
            v = std::move(value);
            return *this;
        }
    }
    members_.emplace_back(std::string(key), std::move(value));
    return *this;
}

const JsonValue* JsonObject::find(std::string_view key) const {
    for (const auto& [k, v] : members_)
        if (k == key) return &v;
    return nullptr;
}

std::string json_escape(std::string_view s) {
    std::string out;
    out.reserve(s.size() + 2);
    for (const char c : s) {
        const auto u = static_cast<unsigned char>(c);
        switch (c) {
            case '"': out += "\\\""; break;
            case '\\': out += "\\\\"; break;
            case '\b': out += "\\b"; break;
            case '\f': out += "\\f"; break;
            case '\n': out += "\\n"; break;
            case '\r': out += "\\r"; break;
            case '\t': out += "\\t"; break;
            default:
                if (u < 0x20) {
                    char buf[8];
                    std::snprintf(buf, sizeof buf, "\\u%04x", u);
                    out += buf;
                } else {
                    out += c;
                }
        }
    }
    return out;
}

std::string json_number(double d) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    return buf;
}

namespace {

std::string non_finite_name(double d) {
    if (std::isnan(d)) return "nan";
    return d > 0 ? "inf" : "-inf";
}

void write_object(std::string& out, const JsonObject& obj, int indent, int level);

/// Writes one value; returns a note when non-finite numbers were replaced by null.
std::string write_value(std::string& out, const JsonValue& value, int indent, int level) {
    std::string note;
    std::visit(
        [&](const auto& v) {
            using T = std::decay_t<decltype(v)>;
            if constexpr (std::is_same_v<T, std::monostate>) {
                out += "null";
            } else if constexpr (std::is_same_v<T, bool>) {
                out += v ? "true" : "false";
            } else if constexpr (std::is_same_v<T, std::int64_t> || std::is_same_v<T, std::uint64_t>) {
                out += std::to_string(v);
            } else if constexpr (std::is_same_v<T, double>) {
                if (std::isfinite(v)) {
                    out += json_number(v);
                } else {
                    out += "null";
                    note = "non-finite value (" + non_finite_name(v) + ") written as null";
                }
            } else if constexpr (std::is_same_v<T, std::string>) {
                out += '"' + json_escape(v) + '"';
            } else if constexpr (std::is_same_v<T, std::vector<double>>) {
                out += '[';
                std::string bad;
                for (std::size_t i = 0; i < v.size(); ++i) {
                    if (i) out += ", ";
                    if (std::isfinite(v[i])) {
                        out += json_number(v[i]);
                    } else {
                        out += "null";
                        bad += (bad.empty() ? "" : ", ") + std::to_string(i) + " (" + non_finite_name(v[i]) + ")";
                    }
                }
                out += ']';
                if (!bad.empty()) note = "non-finite entries at indices " + bad + " written as null";
            } else {
                write_object(out, *v, indent, level);
            }
        },
        value.storage());
    return note;
}

void newline(std::string& out, int indent, int level) {
    if (indent <= 0) return;
    out += '\n';
    out.append(static_cast<std::size_t>(indent * level), ' ');
}

/// An object of at most two members none of which is an object, such as a quantity
/// {"value": 1.5, "unit": "s"}: written on one line.
bool is_small(const JsonObject& obj) {
    if (obj.members().size() > 2) return false;
    for (const auto& [key, value] : obj.members())
        if (std::holds_alternative<std::shared_ptr<JsonObject>>(value.storage())) return false;
    return true;
}

void write_object(std::string& out, const JsonObject& obj, int indent, int level) {
    if (obj.members().empty()) {
        out += "{}";
        return;
    }
    if (indent > 0 && is_small(obj)) {
        out += '{';
        bool first = true;
        for (const auto& [key, value] : obj.members()) {
            if (!first) out += ", ";
            first = false;
            out += '"' + json_escape(key) + "\": ";
            const std::string note = write_value(out, value, 0, 0);
            if (!note.empty()) out += ", \"" + json_escape(key + "_note") + "\": \"" + json_escape(note) + '"';
        }
        out += '}';
        return;
    }
    out += '{';
    bool first = true;
    auto member = [&](const std::string& key) {
        if (!first) out += ',';
        first = false;
        newline(out, indent, level + 1);
        out += '"' + json_escape(key) + "\":";
        if (indent > 0) out += ' ';
    };
    for (const auto& [key, value] : obj.members()) {
        member(key);
        const std::string note = write_value(out, value, indent, level + 1);
        if (!note.empty()) {
            member(key + "_note");
            out += '"' + json_escape(note) + '"';
        }
    }
    newline(out, indent, level);
    out += '}';
}

}  // namespace

std::string to_json(const JsonObject& object, int indent) {
    std::string out;
    write_object(out, object, indent, 0);
    out += '\n';
    return out;
}

void write_json_file(const std::string& path, const JsonObject& object) {
    write_file_atomically(path, to_json(object));
}

}  // namespace screwdem::io
