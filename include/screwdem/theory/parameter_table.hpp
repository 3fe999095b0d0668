#pragma once
/// \file
/// A table of named, typed references into a parameter struct, so `key=value` strings from the
/// command line can be applied without a CLI library. Unknown keys and bad values raise
/// screwdem::InputError naming the valid keys and the closest match (AutoPas-style suggestions).

#include "screwdem/theory/theory_cli.hpp"

#include <functional>
#include <string>
#include <utility>
#include <vector>

namespace screwdem::theory {

/// Binds keys to fields of a parameter struct; the struct must outlive the table.
class ParameterTable {
public:
    /// Binds a real-valued field; values outside [min, max] are rejected.
    void add_real(const std::string& key, double& field, const std::string& unit, const std::string& description,
                  double min = -1e300, double max = 1e300);
    /// Binds an integer field; values below min are rejected.
    void add_integer(const std::string& key, int& field, const std::string& description, int min);
    /// Binds a text field (e.g. a file name).
    void add_text(const std::string& key, std::string& field, const std::string& description);
    /// Binds an enumeration by its words.
    template <class E>
    void add_choice(const std::string& key, E& field, std::vector<std::pair<std::string, E>> words,
                    const std::string& description) {
        std::string unit;
        for (const auto& w : words) unit += (unit.empty() ? "" : "|") + w.first;
        add_entry(
            key, unit, description, "one of " + unit,
            [&field, words](const std::string& v) {
                for (const auto& w : words)
                    if (w.first == v) {
                        field = w.second;
                        return true;
                    }
                return false;
            },
            [&field, words]() {
                for (const auto& w : words)
                    if (w.second == field) return w.first;
                return std::string("?");
            });
    }

    /// Applies key=value; throws InputError for an unknown key or a bad value.
    void set(const std::string& key, const std::string& value);
    /// Keys, units, descriptions and current values.
    std::vector<TheoryParameterInfo> info() const;
    /// All keys, comma separated.
    std::string key_list() const;

private:
    struct Entry {
        TheoryParameterInfo info;
        std::string expected;                           // what a valid value looks like, for error messages
        std::function<bool(const std::string&)> parse;  // false: value rejected
        std::function<std::string()> show;
    };
    void add_entry(const std::string& key, const std::string& unit, const std::string& description,
                   const std::string& expected, std::function<bool(const std::string&)> parse,
                   std::function<std::string()> show);
    std::vector<Entry> entries_;
};

}  // namespace screwdem::theory
