#include "toml_reader.hpp"

#include <charconv>
#include <cmath>
#include <stdexcept>

#include "schema.hpp"
#include "suggest.hpp"

namespace screwdem::scene::detail {

namespace {
/// 'key' (built by appending: GCC 12 warns falsely, -Wrestrict, on "'" + std::string(...)).
std::string quoted_key(std::string_view key) {
    std::string s;
    s.reserve(key.size() + 2);
    s += '\'';
    s += key;
    s += '\'';
    return s;
}
}  // namespace

SourceLocation LoadContext::locate(std::string_view path, const toml::source_region& region) const {
    // The last override wins, so search from the back.
    for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
        const std::string& p = it->first;
        if (path == p || (path.size() > p.size() && path.starts_with(p) && path[p.size()] == '.'))
            return SourceLocation{"--set '" + it->second + "'", 0, 0};
    }
    // A table with no position in the file was created by an override of a key below it.
    if (region.begin.line == 0)
        for (auto it = overrides.rbegin(); it != overrides.rend(); ++it) {
            const std::string& p = it->first;
            if (path.empty() || (p.size() > path.size() && p.starts_with(path) && p[path.size()] == '.'))
                return SourceLocation{"--set '" + it->second + "'", 0, 0};
        }
    return SourceLocation{file, static_cast<int>(region.begin.line), static_cast<int>(region.begin.column)};
}

std::string format_number(double v) {
    char buf[64];
    const auto r = std::to_chars(buf, buf + sizeof buf, v);
    return std::string(buf, r.ptr);
}

std::string describe_type(const toml::node& n) {
    switch (n.type()) {
        case toml::node_type::string: return "a string";
        case toml::node_type::integer: return "an integer";
        case toml::node_type::floating_point: return "a number";
        case toml::node_type::boolean: return "a boolean";
        case toml::node_type::table: return "a table";
        case toml::node_type::array: return "an array";
        default: return "a date/time";
    }
}

TableReader::TableReader(const LoadContext& ctx, const toml::table& table, std::string path, std::string section_id)
    : ctx_(&ctx), table_(&table), path_(std::move(path)), section_id_(std::move(section_id)) {
    const Section& s = section(section_id_);
    display_ = s.display;
    keys_ = &s.keys;
    // Unknown keys first: a misspelt required key should be reported as a typo, not as missing.
    for (auto&& [k, v] : table) {
        const std::string name(k.str());
        bool known = false;
        for (const auto& valid : *keys_) known = known || valid == name;
        if (known) continue;
        std::string fix;
        if (auto m = closest_match(name, *keys_)) {
            fix = "did you mean '" + *m + "'?";
        } else if (auto elsewhere = sections_accepting(name, section_id_); !elsewhere.empty()) {
            fix = "'" + name + "' is a key of " + elsewhere.front() +
                  " (in TOML, keys written after a [table] header belong to that table)";
        } else {
            fix = "remove it; valid keys here: " + quoted_list(*keys_);
        }
        const std::string kp = key_path(name);
        throw InputError(ctx_->locate(kp, k.source()), kp, "unknown key '" + name + "' in " + display_, fix);
    }
}

std::string TableReader::key_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

bool TableReader::has(std::string_view key) const { return node(key) != nullptr; }

const toml::node* TableReader::node(std::string_view key) const {
    require_in_schema(key);
    return table_->get(key);
}

SourceLocation TableReader::where() const {
    // The root table "begins" at 1:1, which would point at whatever the first line holds.
    if (path_.empty()) return SourceLocation{ctx_->file, 0, 0};
    return ctx_->locate(path_, table_->source());
}

SourceLocation TableReader::where(std::string_view key) const {
    const toml::node* n = node(key);
    return n ? ctx_->locate(key_path(key), n->source()) : where();
}

void TableReader::fail(std::string_view key, const std::string& what, const std::string& fix) const {
    throw InputError(where(key), key_path(key), what, fix);
}

void TableReader::fail_here(const std::string& what, const std::string& fix) const {
    throw InputError(where(), path_, what, fix);
}

void TableReader::reject(std::string_view key, const std::string& reason, const std::string& fix) const {
    if (has(key)) fail(key, quoted_key(key) + " " + reason, fix);
}

void TableReader::missing(std::string_view key, const std::string& fix) const {
    throw InputError(where(), key_path(key), "missing required key '" + std::string(key) + "' in " + display_, fix);
}

void TableReader::wrong_type(std::string_view key, const std::string& expected, const std::string& example) const {
    const toml::node* n = node(key);
    fail(key, quoted_key(key) + " must be " + expected + ", not " + describe_type(*n), "write " + example);
}

namespace {
/// Integers that a double holds exactly: |v| <= 2^53 (IEEE 754 binary64 has a 53-bit significand).
constexpr std::int64_t exact_integer_limit = std::int64_t{1} << 53;

/// The value of a number node as a double, or nullopt when it is an integer a double cannot hold
/// exactly (toml++ then gives no double at all; such a value is never meant as a float key).
std::optional<double> as_double(const toml::node& n) {
    if (n.is_integer()) {
        const std::int64_t i = *n.value_exact<std::int64_t>();
        if (i > exact_integer_limit || i < -exact_integer_limit) return std::nullopt;
        return static_cast<double>(i);
    }
    return n.value<double>();
}

std::string integer_range_fix(std::string_view what) {
    return std::string(what) +
           " beyond +-2^53 = +-9007199254740992 is not exactly representable: write it as a float "
           "(e.g. 1e16) or give a value in range";
}
}  // namespace

std::optional<double> TableReader::number(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_number())
        wrong_type(key, "a number", std::string(key) + " = <number> (plain SI value: no quotes, no unit)");
    const std::optional<double> v = as_double(*n);
    if (!v)
        fail(key,
             quoted_key(key) + " = " + std::to_string(*n->value_exact<std::int64_t>()) +
                 " is an integer outside the range of a number key (-2^53 to 2^53)",
             integer_range_fix("an integer"));
    check(std::isfinite(*v), key, quoted_key(key) + " must be finite", "give a finite number");
    return v;
}

double TableReader::required_number(std::string_view key, const std::string& fix) const {
    if (auto v = number(key)) return *v;
    missing(key, fix);
}

std::optional<std::uint64_t> TableReader::count(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const std::string example = std::string(key) + " = 1000 (a whole number >= 0)";
    if (n->is_integer()) {
        const std::int64_t v = n->value<std::int64_t>().value_or(0);
        check(v >= 0, key, quoted_key(key) + " must be >= 0 (got " + std::to_string(v) + ")", "write " + example);
        return static_cast<std::uint64_t>(v);
    }
    if (n->is_floating_point()) {
        const double v = n->value<double>().value_or(0.0);
        check(std::isfinite(v) && v >= 0 && v == std::floor(v) && v < 1.8e19, key,
              quoted_key(key) + " must be a whole number >= 0 (got " + format_number(v) + ")", "write " + example);
        return static_cast<std::uint64_t>(v);
    }
    wrong_type(key, "an integer", example);
}

std::optional<bool> TableReader::boolean(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_boolean()) wrong_type(key, "a boolean", std::string(key) + " = true (or false, no quotes)");
    return n->value<bool>();
}

std::optional<std::string> TableReader::string(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    if (!n->is_string()) wrong_type(key, "a string", std::string(key) + " = \"...\" (in quotes)");
    return n->value<std::string>();
}

std::string TableReader::required_string(std::string_view key, const std::string& fix) const {
    if (auto v = string(key)) return *v;
    missing(key, fix);
}

std::optional<Vec3> TableReader::vec3(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const std::string example = std::string(key) + " = [x, y, z] (three numbers)";
    const toml::array* a = n->as_array();
    if (!a) wrong_type(key, "an array of three numbers", example);
    if (a->size() != 3)
        fail(key, quoted_key(key) + " must have 3 components, not " + std::to_string(a->size()), "write " + example);
    Vec3 v;
    for (int i = 0; i < 3; ++i) {
        const toml::node& e = *a->get(static_cast<std::size_t>(i));
        if (!e.is_number())
            fail(key,
                 "component " + std::to_string(i) + " of '" + std::string(key) + "' must be a number, not " +
                     describe_type(e),
                 "write " + example);
        const std::optional<double> x = as_double(e);
        if (!x)
            fail(key,
                 "component " + std::to_string(i) + " of '" + std::string(key) + "' is an integer outside -2^53 to 2^53",
                 integer_range_fix("an integer"));
        v[i] = *x;
        check(std::isfinite(v[i]), key,
              "component " + std::to_string(i) + " of '" + std::string(key) + "' must be finite", "write " + example);
    }
    return v;
}

std::optional<std::vector<double>> TableReader::numbers(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const std::string example = std::string(key) + " = [a, b, ...] (numbers)";
    const toml::array* a = n->as_array();
    if (!a) wrong_type(key, "an array of numbers", example);
    std::vector<double> out;
    for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::node& e = *a->get(i);
        if (!e.is_number())
            fail(key,
                 "element " + std::to_string(i) + " of '" + std::string(key) + "' must be a number, not " +
                     describe_type(e),
                 "write " + example);
        const std::optional<double> x = as_double(e);
        if (!x)
            fail(key,
                 "element " + std::to_string(i) + " of '" + std::string(key) + "' is an integer outside -2^53 to 2^53",
                 integer_range_fix("an integer"));
        out.push_back(*x);
        check(std::isfinite(out.back()), key, "element " + std::to_string(i) + " must be finite", "write " + example);
    }
    return out;
}

Vec3 TableReader::required_vec3(std::string_view key, const std::string& fix) const {
    if (auto v = vec3(key)) return *v;
    missing(key, fix);
}

std::string TableReader::string_choice(std::string_view key, const std::vector<std::string>& names) const {
    const toml::node* n = node(key);
    if (!n->is_string())
        wrong_type(key, "one of the strings " + quoted_list(names), std::string(key) + " = \"" + names.front() + "\"");
    const std::string v = *n->value<std::string>();
    for (const auto& name : names)
        if (name == v) return v;
    fail(key, "'" + v + "' is not a valid value of '" + std::string(key) + "'", suggestion(v, names, "values"));
}

std::optional<TableReader> TableReader::table(std::string_view key, const std::string& section_id) const {
    const toml::node* n = node(key);
    if (!n) return std::nullopt;
    const toml::table* t = n->as_table();
    if (!t)
        wrong_type(key, "a table", "[" + key_path(key) + "] with its keys below, or " + std::string(key) + " = { ... }");
    return TableReader(*ctx_, *t, key_path(key), section_id);
}

std::vector<TableReader> TableReader::tables(std::string_view key, const std::string& section_id) const {
    std::vector<TableReader> out;
    const toml::node* n = node(key);
    if (!n) return out;
    const toml::array* a = n->as_array();
    if (!a) {
        const std::string hint = n->is_table() ? " (single brackets make one table; [[" + std::string(key) +
                                                     "]] adds an entry to the array)"
                                               : "";
        fail(key, quoted_key(key) + " must be an array of tables, not " + describe_type(*n) + hint,
             "write each entry as [[" + std::string(key) + "]] followed by its keys");
    }
    for (std::size_t i = 0; i < a->size(); ++i) {
        const toml::table* t = a->get(i)->as_table();
        const std::string p = key_path(key) + "." + std::to_string(i);
        if (!t)
            throw InputError(ctx_->locate(p, a->get(i)->source()), p,
                             "entry " + std::to_string(i) + " of '" + std::string(key) + "' must be a table, not " +
                                 describe_type(*a->get(i)),
                             "write each entry as [[" + std::string(key) + "]] followed by its keys");
        out.emplace_back(*ctx_, *t, p, section_id);
    }
    return out;
}

const toml::table* TableReader::raw_table(std::string_view key) const {
    const toml::node* n = node(key);
    if (!n) return nullptr;
    if (!n->is_table()) wrong_type(key, "a table", "[" + key_path(key) + "] with key = value lines below it");
    return n->as_table();
}

void TableReader::require_in_schema(std::string_view key) const {
    for (const auto& k : *keys_)
        if (k == key) return;
    throw std::logic_error("scene loader reads key '" + std::string(key) + "' not listed in schema section '" +
                           section_id_ + "'");
}

}  // namespace screwdem::scene::detail
