#include <cmath>

#include "screwdem/core/constants.hpp"
#include "sections.hpp"
#include "suggest.hpp"

namespace screwdem::scene::detail {

std::vector<CoarseGrainingSpec> read_coarse_graining(const TableReader& root, const std::vector<MeshWallSpec>& meshes) {
    std::vector<CoarseGrainingSpec> out;
    using G = CoarseGrainingSpec::Grid;
    using K = CoarseGrainingSpec::Kernel;
    for (const TableReader& r : root.tables("cg", "cg")) {
        CoarseGrainingSpec c;
        c.where = r.where();
        c.name = r.string("name").value_or("cg" + std::to_string(out.size()));
        for (const auto& p : out)
            r.check(p.name != c.name, "name", "coarse-graining name '" + c.name + "' is used twice",
                    "give each [[cg]] a unique name");
        c.grid = r.choice<G>("grid",
                             {{"cartesian", G::cartesian}, {"cylindrical", G::cylindrical}, {"helical", G::helical}},
                             G::cartesian);
        c.kernel = r.choice<K>("kernel", {{"gaussian", K::gaussian}, {"lucy", K::lucy}}, K::gaussian);
        c.width = r.required_number("width", "width = <kernel width in m, e.g. one particle diameter>");
        r.check(c.width > 0, "width", "the kernel width must be > 0 m", "give the width in metres, e.g. 0.004");
        const std::array<const char*, 3> names = c.grid == G::cartesian ? std::array<const char*, 3>{"x", "y", "z"}
                                                 : c.grid == G::cylindrical
                                                     ? std::array<const char*, 3>{"r", "theta", "z"}
                                                     : std::array<const char*, 3>{"r", "zeta", "phi"};
        for (const char* k : {"x", "y", "z", "r", "theta", "zeta", "phi"}) {
            bool used = false;
            for (const char* n : names) used |= std::string(k) == n;
            if (!used)
                r.reject(k,
                         std::string("a ") +
                             (c.grid == G::cartesian     ? "cartesian"
                              : c.grid == G::cylindrical ? "cylindrical"
                                                         : "helical") +
                             " grid has the axes " + names[0] + ", " + names[1] + ", " + names[2],
                         "remove it or change 'grid'");
        }
        for (int a = 0; a < 3; ++a) {
            c.axes[a] = r.required_vec3(names[a], std::string(names[a]) +
                                                      " = [lo, hi, cells] (cells = 0: averaged over [lo, hi])");
            r.check(c.axes[a].y > c.axes[a].x, names[a], "the axis range needs lo < hi",
                    "write [lo, hi, cells] with lo < hi");
            r.check(c.axes[a].z >= 0 && c.axes[a].z == std::floor(c.axes[a].z) && c.axes[a].z <= 1e6, names[a],
                    "the cell count must be a whole number >= 0", "write [lo, hi, cells], cells = 0 to average the axis");
        }
        if (c.grid == G::cartesian) {
            for (const char* k : {"origin", "axis", "reference", "pitch", "follow_mesh"})
                r.reject(k, "a cartesian grid has no symmetry axis",
                         "remove it or use grid = \"cylindrical\" / \"helical\"");
        } else {
            c.origin = r.vec3("origin").value_or(c.origin);
            c.axis = r.vec3("axis").value_or(c.axis);
            c.reference = r.vec3("reference").value_or(c.reference);
            r.check(norm(c.axis) > 0, "axis", "the axis direction is zero", "e.g. axis = [1, 0, 0]");
            r.check(norm(cross(c.axis, c.reference)) > 1e-9 * norm(c.axis) * norm(c.reference), "reference",
                    "the reference direction (θ = 0) must not be parallel to the axis", "e.g. reference = [0, 1, 0]");
            if (c.grid == G::helical) {
                c.pitch = r.required_number("pitch", "pitch = <helix pitch in m, e.g. the screw pitch>");
                r.check(c.pitch != 0, "pitch", "the helix pitch must be non-zero", "give the screw pitch in m");
                c.follow_mesh = r.string("follow_mesh").value_or("");
                if (!c.follow_mesh.empty()) {
                    bool found = false;
                    for (const auto& m : meshes) found |= m.name == c.follow_mesh;
                    std::vector<std::string> mn;
                    for (const auto& m : meshes) mn.push_back(m.name);
                    r.check(found, "follow_mesh", "no [[mesh]] is called '" + c.follow_mesh + "'",
                            mn.empty() ? std::string("define the [[mesh]] first")
                                       : "use one of the mesh names, e.g. '" + mn[0] + "'");
                }
            } else {
                r.reject("pitch", "only helical grids have a pitch", "remove it or use grid = \"helical\"");
                r.reject("follow_mesh", "only helical grids follow a mesh", "remove it or use grid = \"helical\"");
            }
        }
        c.start = r.number("start", c.start);
        c.end = r.number("end", c.end);
        r.check(c.start >= 0 && c.end > c.start, "end", "the sampling window needs 0 <= start < end", "give times in s");
        c.every = r.count("every").value_or(c.every);
        r.check(c.every >= 1, "every", "sample every N >= 1 steps", "e.g. every = 100");
        c.fabric = r.boolean("fabric").value_or(false);
        out.push_back(c);
    }
    return out;
}

}  // namespace screwdem::scene::detail
