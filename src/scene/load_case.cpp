#include "screwdem/scene/load_case.hpp"

#include <fstream>
#include <sstream>

#include "overrides.hpp"
#include "sections.hpp"
#include "toml_reader.hpp"
#include "toml_writer.hpp"

namespace screwdem::scene {

namespace {

/// Writes the absolute paths the Scene uses back into the tree, so the resolved case.toml loads
/// the same files from wherever it is stored.
void store_resolved_paths(toml::table& root, const Scene& s) {
    auto set_files = [&](const char* key, auto&& file_of, std::size_t n) {
        toml::array* a = root[key].as_array();
        for (std::size_t i = 0; a && i < n && i < a->size(); ++i) {
            toml::table* t = a->get(i)->as_table();
            if (t && t->contains("file") && !file_of(i).empty()) t->insert_or_assign("file", file_of(i));
        }
    };
    set_files(
        "import", [&](std::size_t i) { return s.imports[i].file; }, s.imports.size());
    set_files(
        "mesh", [&](std::size_t i) { return s.meshes[i].file; }, s.meshes.size());
}

Scene build_scene(toml::table& root, const detail::LoadContext& ctx, const std::filesystem::path& base_dir) {
    using namespace detail;
    const TableReader top(ctx, root, "", "");
    Scene s;
    s.source_file = ctx.file;
    s.title = top.string("title").value_or("");
    s.materials = read_materials(top);
    MaterialNames names;
    for (const auto& m : s.materials) names.push_back(m.name);
    read_domain(top, names, s);
    s.contact = read_contact(top);
    s.interactions = read_interactions(top, s.contact, names);
    s.insertions = read_insertions(top, names, s.box);
    s.imports = read_imports(top, names, base_dir);
    s.outlets = read_outlets(top);
    s.meshes = read_meshes(top, names, base_dir);
    s.coarse_graining = read_coarse_graining(top, s.meshes);
    s.time = read_time(top);
    s.neighbour = read_neighbour(top);
    s.output = read_output(top);
    cross_checks(top, s);
    store_resolved_paths(root, s);
    s.resolved_toml = write_toml(root);
    return s;
}

}  // namespace

Scene load_case_from_string(const std::string& text, const std::string& virtual_name,
                            const std::vector<std::string>& overrides) {
    detail::LoadContext ctx;
    ctx.file = virtual_name;
    toml::table root;
    try {
        root = toml::parse(text, std::string_view(virtual_name));
    } catch (const toml::parse_error& e) {
        const auto& b = e.source().begin;
        throw InputError(SourceLocation{virtual_name, static_cast<int>(b.line), static_cast<int>(b.column)}, "",
                         "TOML syntax: " + std::string(e.description()),
                         "correct the TOML syntax at this position (see https://toml.io/en/v1.0.0)");
    }
    detail::apply_overrides(root, overrides, ctx);
    return build_scene(root, ctx, std::filesystem::path(virtual_name).parent_path());
}

Scene load_case(const std::string& path, const std::vector<std::string>& overrides) {
    std::ifstream in(path, std::ios::binary);
    if (!in)
        throw InputError(SourceLocation{path, 0, 0}, "", "cannot open the case file",
                         "check the path (it is relative to the current directory)");
    std::ostringstream text;
    text << in.rdbuf();
    return load_case_from_string(text.str(), path, overrides);
}

}  // namespace screwdem::scene
