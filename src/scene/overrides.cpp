#include "overrides.hpp"

#include <algorithm>
#include <cctype>

namespace screwdem::scene::detail {

namespace {

std::string trim(std::string s) {
    auto blank = [](unsigned char c) { return std::isspace(c) != 0; };
    s.erase(s.begin(), std::find_if_not(s.begin(), s.end(), blank));
    s.erase(std::find_if_not(s.rbegin(), s.rend(), blank).base(), s.end());
    return s;
}

bool is_index(const std::string& s) {
    return !s.empty() && s.size() < 10 &&
           std::all_of(s.begin(), s.end(), [](unsigned char c) { return std::isdigit(c); });
}

/// The value as a TOML node: parsed as a TOML value if it is one, else taken as a bare string.
toml::table parse_value(const std::string& value, const SourceLocation& where, const std::string& key) {
    try {
        toml::table t = toml::parse("v = " + value, std::string_view("--set"));
        if (t.size() == 1 && t.contains("v")) return t;
    } catch (const toml::parse_error& e) {
        const char c = value.empty() ? '\0' : value.front();
        if (c == '[' || c == '{' || c == '"' || c == '\'')
            throw InputError(where, key, "the value '" + value + "' is not valid TOML: " + std::string(e.description()),
                             "write it as in a case file, e.g. [0.0, 0.0, -9.81], { kind = \"box\", ... } or \"text\"");
    }
    toml::table t;
    t.insert("v", value);  // bare word, e.g. contact.normal=linear
    return t;
}

}  // namespace

void apply_overrides(toml::table& root, const std::vector<std::string>& overrides, LoadContext& ctx) {
    for (const std::string& text : overrides) {
        const SourceLocation where{"--set '" + text + "'", 0, 0};
        const auto eq = text.find('=');
        if (eq == std::string::npos)
            throw InputError(where, "", "an override must have the form key.path=value",
                             "e.g. --set time.end_time=1.0 or --set insertion.0.count=5000");
        const std::string key = trim(text.substr(0, eq));
        const std::string value = trim(text.substr(eq + 1));
        std::vector<std::string> segments;
        for (std::size_t start = 0;;) {
            const auto dot = key.find('.', start);
            segments.push_back(trim(key.substr(start, dot == std::string::npos ? std::string::npos : dot - start)));
            if (dot == std::string::npos) break;
            start = dot + 1;
        }
        if (std::any_of(segments.begin(), segments.end(), [](const std::string& s) { return s.empty(); }))
            throw InputError(where, key, "the key path '" + key + "' has an empty part",
                             "write dotted keys such as time.dt or materials.0.density");
        if (value.empty())
            throw InputError(where, key, "the override of '" + key + "' has no value", "write " + key + "=<value>");

        toml::table parsed = parse_value(value, where, key);
        toml::node* cur = &root;
        std::string path;  // normalised path of cur (indices without leading zeros)
        for (std::size_t i = 0; i < segments.size(); ++i) {
            const std::string& seg = segments[i];
            const bool last = i + 1 == segments.size();
            std::string child_path;
            if (toml::table* t = cur->as_table()) {
                child_path = path.empty() ? seg : path + "." + seg;
                if (last) {
                    parsed.get("v")->visit([&](auto&& n) { t->insert_or_assign(seg, std::move(n)); });
                    path = child_path;
                    break;
                }
                if (!t->contains(seg)) t->insert(seg, toml::table{});
                cur = t->get(seg);
            } else if (toml::array* a = cur->as_array()) {
                if (!is_index(seg))
                    throw InputError(where, key, "'" + path + "' is an array; '" + seg + "' is not an index into it",
                                     "address an entry by its 0-based index, e.g. " + path + ".0" +
                                         (a->empty() || a->get(0)->is_table() ? ".<key>" : ""));
                const std::size_t index = std::stoul(seg);
                if (index >= a->size())
                    throw InputError(where, key,
                                     "index " + std::to_string(index) + " is out of range: '" + path + "' has " +
                                         std::to_string(a->size()) + " entr" + (a->size() == 1 ? "y" : "ies"),
                                     a->empty() ? "add the entry to the case file first"
                                                : "use an index from 0 to " + std::to_string(a->size() - 1));
                child_path = path + "." + std::to_string(index);
                if (last) {
                    parsed.get("v")->visit(
                        [&](auto&& n) { a->replace(a->cbegin() + static_cast<std::ptrdiff_t>(index), std::move(n)); });
                    path = child_path;
                    break;
                }
                cur = a->get(index);
            } else {
                throw InputError(where, key, "'" + path + "' is " + describe_type(*cur) + ", it has no key '" + seg + "'",
                                 "override '" + path + "' itself, e.g. --set " + path + "=<value>");
            }
            path = child_path;
        }
        ctx.overrides.emplace_back(path, text);
    }
}

}  // namespace screwdem::scene::detail
