#pragma once
/// \file
/// Typed, located access to one TOML table of a case file (private to the scene module; the only
/// place besides load_case.cpp and overrides.cpp that sees toml++). A TableReader knows the table's
/// key path ("insertion.0.size") and schema section, rejects unknown keys when it is made, and turns
/// every wrong type, missing key or bad value into an InputError at the value's file:line:column
/// (or at the `--set` that produced it).

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include <toml++/toml.h>

#include "screwdem/core/error.hpp"
#include "screwdem/core/vec3.hpp"

namespace screwdem::scene::detail {

/// What all readers of one load share: the file name and the applied overrides.
struct LoadContext {
    std::string file;                                            ///< case file name as given (used in messages)
    std::vector<std::pair<std::string, std::string>> overrides;  ///< (key path, original "--set" text)

    /// Location of the node at key path `path`: the `--set` that wrote it (or a parent of it),
    /// else its position in the file.
    SourceLocation locate(std::string_view path, const toml::source_region& region) const;
};

/// Shortest decimal text that reads back as exactly v (std::to_chars).
std::string format_number(double v);

/// "a string", "an integer", ... for messages about a node's type.
std::string describe_type(const toml::node& n);

/// Reader of one table. Cheap to copy (holds pointers into the parsed tree).
class TableReader {
public:
    /// `path` is the key path of the table ("" for the root), `section_id` its schema section.
    /// Throws InputError for the first key of the table that the section does not accept.
    TableReader(const LoadContext& ctx, const toml::table& table, std::string path, std::string section_id);

    /// The load this table belongs to.
    const LoadContext& context() const { return *ctx_; }
    /// Key path of the table ("interactions.0").
    const std::string& path() const { return path_; }
    /// Key path of one of its keys ("interactions.0.friction").
    std::string key_path(std::string_view key) const;
    /// How messages name the table ("[[interactions]]").
    const std::string& display() const { return display_; }
    /// True if the key is present.
    bool has(std::string_view key) const;
    /// The node under key, or nullptr.
    const toml::node* node(std::string_view key) const;
    /// Location of the table itself.
    SourceLocation where() const;
    /// Location of the value under key (the table's location when absent).
    SourceLocation where(std::string_view key) const;

    /// Throws InputError located at key's value.
    [[noreturn]] void fail(std::string_view key, const std::string& what, const std::string& fix) const;
    /// Throws InputError located at the table.
    [[noreturn]] void fail_here(const std::string& what, const std::string& fix) const;
    /// fail(key, what, fix) unless ok.
    void check(bool ok, std::string_view key, const std::string& what, const std::string& fix) const {
        if (!ok) fail(key, what, fix);
    }
    /// Fails if key is present: it does not apply in this configuration (`reason`).
    void reject(std::string_view key, const std::string& reason, const std::string& fix) const;
    /// Fails with a "missing required key" error.
    [[noreturn]] void missing(std::string_view key, const std::string& fix) const;

    /// A number (integer or float, finite); nullopt when absent.
    std::optional<double> number(std::string_view key) const;
    /// A number, or `fallback` when absent.
    double number(std::string_view key, double fallback) const { return number(key).value_or(fallback); }
    /// A number that must be present (`fix` tells what to write).
    double required_number(std::string_view key, const std::string& fix) const;
    /// A non-negative integer (a float with an integral value is accepted); nullopt when absent.
    std::optional<std::uint64_t> count(std::string_view key) const;
    /// A boolean; nullopt when absent.
    std::optional<bool> boolean(std::string_view key) const;
    /// A string; nullopt when absent.
    std::optional<std::string> string(std::string_view key) const;
    /// A string that must be present.
    std::string required_string(std::string_view key, const std::string& fix) const;
    /// An array of exactly three numbers; nullopt when absent.
    std::optional<Vec3> vec3(std::string_view key) const;
    /// An array of numbers of any length; nullopt when absent.
    std::optional<std::vector<double>> numbers(std::string_view key) const;
    /// A vector that must be present.
    Vec3 required_vec3(std::string_view key, const std::string& fix) const;
    /// One of the named options (with "did you mean" on a typo); `fallback` when absent.
    template <class E>
    E choice(std::string_view key, const std::vector<std::pair<std::string, E>>& options, E fallback) const;
    /// A sub-table (standard or inline) read against schema section `section_id`; nullopt when absent.
    std::optional<TableReader> table(std::string_view key, const std::string& section_id) const;
    /// An array of tables ([[key]]), each read against `section_id`; empty when absent.
    std::vector<TableReader> tables(std::string_view key, const std::string& section_id) const;
    /// The raw sub-table under key (for free-form tables such as mesh parameters), or nullptr.
    const toml::table* raw_table(std::string_view key) const;

private:
    std::string string_choice(std::string_view key, const std::vector<std::string>& names) const;
    void require_in_schema(std::string_view key) const;
    [[noreturn]] void wrong_type(std::string_view key, const std::string& expected, const std::string& example) const;

    const LoadContext* ctx_;
    const toml::table* table_;
    std::string path_;
    std::string section_id_;
    std::string display_;
    const std::vector<std::string>* keys_;
};

template <class E>
E TableReader::choice(std::string_view key, const std::vector<std::pair<std::string, E>>& options, E fallback) const {
    if (!has(key)) return fallback;
    std::vector<std::string> names;
    for (const auto& o : options) names.push_back(o.first);
    const std::string picked = string_choice(key, names);
    for (const auto& o : options)
        if (o.first == picked) return o.second;
    return fallback;  // unreachable: string_choice only returns one of the names
}

}  // namespace screwdem::scene::detail
