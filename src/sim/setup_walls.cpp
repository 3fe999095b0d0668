// The walls stage of the set-up (setup_stages.hpp): [[mesh]] walls read or generated, checked,
// binned for wall stress, and the clearance test insertion uses against them.

#include <algorithm>
#include <cmath>
#include <iostream>
#include <sstream>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/mesh_command.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/solid_inside.hpp"
#include "screwdem/geometry/validation.hpp"
#include "setup_stages.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

namespace {

/// The mesh of a [[mesh]] block: read from its file (checked) or generated.
TriangleMesh mesh_of(const scene::MeshWallSpec& spec, std::ostream* warn) {
    if (spec.file.empty()) {
        TriangleMesh m = geometry::generate_part(spec.generator, spec.generator_parameters, spec.where).mesh;
        m.name = spec.name;
        return m;
    }
    TriangleMesh m;
    try {
        m = geometry::read_mesh(spec.file);
    } catch (const InputError&) {
        throw;
    } catch (const std::exception& e) {
        throw InputError(spec.where, "mesh.file", std::string("cannot read mesh '") + spec.file + "': " + e.what(),
                         "check the path (relative to the case file) and the format (STL, OFF, OBJ)");
    }
    m.name = spec.name;
    geometry::ValidationOptions vo;
    const geometry::ValidationReport r = geometry::validate_mesh(m, vo);
    if (r.invalid_indices > 0 || r.degenerate_faces > 0 || r.duplicate_faces > 0) {
        std::string what = "mesh '" + spec.file + "' is not usable as a wall:";
        for (const auto& p : r.problems) what += "\n    " + p;
        throw InputError(spec.where, "mesh.file", what,
                         "repair the mesh (e.g. remove degenerate and duplicate faces) or "
                         "regenerate it with `screwdem mesh`");
    }
    if (warn && !r.problems.empty()) {
        *warn << "warning: mesh '" << spec.name << "' (" << spec.file << "): contact does not depend on the normal "
              << "orientation, but note:";
        for (const auto& p : r.problems) *warn << "\n    " << p;
        *warn << "\n";
    }
    return m;
}

/// Degenerate triangles are dropped by MeshWall (no normal): say how many, and refuse a wall
/// left without any (particles would pass through it unnoticed).
void warn_dropped_triangles(const walls::MeshWall& wall, const scene::MeshWallSpec& spec) {
    const std::size_t dropped = wall.dropped_triangles();
    if (dropped == 0) return;
    std::ostringstream w;
    w << "mesh '" << wall.name() << "'" << (spec.file.empty() ? "" : " (" + spec.file + ")") << ": " << dropped
      << " of " << dropped + wall.triangle_count() << " triangles dropped as degenerate (area below "
      << walls::degenerate_area_ratio << " x its longest edge^2, or a repeated vertex)";
    const std::string what = w.str();
    if (wall.triangle_count() == 0)
        throw InputError(spec.where, "mesh", what + ": no triangle is left",
                         "repair the mesh (every triangle is degenerate), or remove this [[mesh]]");
    std::cerr << "warning: " << what << "; particles cannot touch them\n";
}

walls::WallMotion motion_of(const scene::MeshWallSpec& spec) {
    walls::WallMotion m;
    m.start_time = spec.start_time;
    if (spec.motion == scene::MeshWallSpec::Motion::rotate) {
        m.axis_point = spec.axis_point;
        m.axis_direction = spec.axis_direction;
        m.angular_velocity = spec.angular_velocity;
        m.spin_up_time = spec.spin_up_time;
    } else if (spec.motion == scene::MeshWallSpec::Motion::translate) {
        m.velocity = spec.velocity;
    }
    return m;
}

/// The wall-stress binning a [[mesh]] block asks for (stress_axial_bins > 0).
walls::StressBinning stress_binning_of(const scene::MeshWallSpec& m) {
    walls::StressBinning b;
    b.axis_point = m.stress_axis_point;
    b.axis_direction = m.stress_axis_direction;
    const Vec3 a = normalized(m.stress_axis_direction);
    b.reference_direction = std::fabs(a.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
    b.axial_min = m.stress_axial_min;
    b.axial_max = m.stress_axial_max;
    b.axial_bins = static_cast<int>(m.stress_axial_bins);
    b.angular_bins = static_cast<int>(m.stress_angular_bins);
    return b;
}

}  // namespace

void walls_stage(SimState& s, bool restart) {
    // Only insertion needs the inside test; a restart inserts nothing before its first step.
    const bool inserts = std::any_of(s.scene.insertions.begin(), s.scene.insertions.end(), [&](const auto& ins) {
        return !restart || ins.kind != scene::InsertionSpec::Kind::fill;
    });
    for (const auto& m : s.scene.meshes) {
        TriangleMesh mesh = mesh_of(m, &std::cerr);
        s.mesh_solids.push_back(inserts ? geometry::SolidInsideTest::of_closed(mesh) : std::nullopt);
        if (s.mesh_solids.back())
            std::cerr << "note: mesh '" << (m.name.empty() ? mesh.name : m.name)
                      << "' bounds a solid (closed, normals outward): insertion keeps particle centres out of it\n";
        const std::size_t k = s.meshes.add(walls::MeshWall(std::move(mesh), s.table.index_of(m.material, m.where),
                                                           motion_of(m)),
                                           2.0 * (s.setup_max_radius + s.skin));
        warn_dropped_triangles(s.meshes[k].wall, m);
        if (m.stress_axial_bins > 0) s.meshes.bin_stress(k, stress_binning_of(m));
    }
}

bool clear_of_meshes(const SimState& s, const Vec3& x, double r) {
    // Looks only at the triangles binned near x, so insertion stays O(attempts) rather than
    // O(attempts × triangles); the inside test (an AABB ray query) runs only for spheres that
    // touch no surface, the only ones it can still reject.
    const auto& set = s.meshes;
    for (std::size_t w = 0; w < set.size(); ++w) {
        const auto& st = set[w];
        const Vec3 xb = st.wall.pose().to_body(x);
        const auto& g = st.grid;
        if (g.cell <= 0) continue;
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = std::max(0, static_cast<int>(std::floor((xb[a] - r - g.origin[a]) / g.cell)));
            hi[a] = std::min(g.n[a] - 1, static_cast<int>(std::floor((xb[a] + r - g.origin[a]) / g.cell)));
        }
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const std::size_t c = g.index(i, j, k);
                    for (std::uint32_t q = g.offset[c]; q < g.offset[c + 1]; ++q) {
                        const auto cp = walls::closest_point(st.wall.geometry()[g.item[q]], xb);
                        if (norm2(cp.point - xb) < r * r) return false;
                    }
                }
    }
    for (std::size_t w = 0; w < s.mesh_solids.size(); ++w)
        if (s.mesh_solids[w] && s.mesh_solids[w]->contains(set[w].wall.pose().to_body(x))) return false;
    return true;
}

ClearancePredicate mesh_clearance(const SimState& s) {
    if (s.meshes.size() == 0) return {};
    return [&s](const Vec3& x, double r) { return clear_of_meshes(s, x, r); };
}

std::vector<walls::TriangleGeometry> mesh_world_triangles(const SimState& s) {
    std::vector<walls::TriangleGeometry> out;
    for (std::size_t w = 0; w < s.meshes.size(); ++w) {
        const auto& pose = s.meshes[w].wall.pose();
        for (const auto& t : s.meshes[w].wall.geometry())
            out.push_back(walls::make_triangle_geometry(pose.to_world(t.a), pose.to_world(t.a + t.ab),
                                                        pose.to_world(t.a + t.ac)));
    }
    return out;
}

}  // namespace screwdem::sim
