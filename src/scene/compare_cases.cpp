/// \file
/// Key-by-key comparison of two resolved case texts (a checkpoint's and a restart's).

#include <map>
#include <sstream>

#include <toml++/toml.h>

#include "screwdem/scene/load_case.hpp"

namespace screwdem::scene {

namespace {

/// Every leaf of the tree as dotted key path -> value text (arrays of tables by index; arrays of
/// values and inline tables compared as a whole through their text).
void flatten(const toml::node& n, const std::string& path, std::map<std::string, std::string>& out) {
    if (const toml::table* t = n.as_table()) {
        for (auto&& [k, v] : *t)
            flatten(v, path.empty() ? std::string(k.str()) : path + "." + std::string(k.str()), out);
        return;
    }
    if (const toml::array* a = n.as_array(); a && !a->empty() && a->is_array_of_tables()) {
        for (std::size_t i = 0; i < a->size(); ++i) flatten(*a->get(i), path + "." + std::to_string(i), out);
        return;
    }
    std::ostringstream text;
    n.visit([&](auto&& v) { text << v; });
    out[path] = text.str();
}

/// Keys a restart may change: they do not enter the trajectory (or are compared otherwise).
bool may_differ(const std::string& key) {
    if (key == "title" || key == "time.end_time" || key.rfind("output.", 0) == 0) return true;
    return key.size() > 5 && key.compare(key.size() - 5, 5, ".file") == 0;
}

std::map<std::string, std::string> leaves(const std::string& text, const char* which) {
    toml::table root;
    try {
        root = toml::parse(text, std::string_view(which));
    } catch (const toml::parse_error& e) {
        throw InputError({which}, "", "the resolved case text does not parse: " + std::string(e.description()),
                         "restart from a checkpoint written by this screwdem version, or start a new run");
    }
    std::map<std::string, std::string> out;
    flatten(root, "", out);
    return out;
}

}  // namespace

std::optional<std::string> first_case_difference(const std::string& first, const std::string& second,
                                                 const std::string& first_name, const std::string& second_name) {
    const auto a = leaves(first, "first case"), b = leaves(second, "second case");
    auto ia = a.begin(), ib = b.begin();
    // Both maps are sorted by key: walk them together, so the first difference in key order wins.
    while (ia != a.end() || ib != b.end()) {
        if (ia != a.end() && may_differ(ia->first)) {
            ++ia;
            continue;
        }
        if (ib != b.end() && may_differ(ib->first)) {
            ++ib;
            continue;
        }
        if (ib == b.end() || (ia != a.end() && ia->first < ib->first))
            return "key '" + ia->first + "' (= " + ia->second + ") is only in " + first_name;
        if (ia == a.end() || ib->first < ia->first)
            return "key '" + ib->first + "' (= " + ib->second + ") is only in " + second_name;
        if (ia->second != ib->second)
            return "key '" + ia->first + "' is " + ia->second + " in " + first_name + " and " + ib->second + " in " +
                   second_name;
        ++ia;
        ++ib;
    }
    return std::nullopt;
}

std::string physics_text(const std::string& text) {
    std::string out;
    for (const auto& [key, value] : leaves(text, "case text"))
        if (!may_differ(key)) out += key + " = " + value + "\n";
    return out;
}

}  // namespace screwdem::scene
