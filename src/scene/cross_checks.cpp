#include "sections.hpp"

#include <sstream>

namespace screwdem::scene::detail {

namespace {

bool has_pair(const Scene& s, const std::string& a, const std::string& b) {
    for (const auto& i : s.interactions)
        if ((i.a == a && i.b == b) || (i.a == b && i.b == a)) return true;
    return false;
}

std::string pair_fix(const std::string& a, const std::string& b) {
    return "add\n    [[interactions]]\n    a = \"" + a + "\"\n    b = \"" + b +
           "\"\n    restitution = 0.5\n    friction = 0.5";
}

}  // namespace

void cross_checks(const TableReader& root, const Scene& scene) {
    if (scene.insertions.empty() && scene.imports.empty())
        root.fail_here("the case has no particles", "add an [[insertion]] (or an [[import]]) block");
    if (scene.time.dt > 0) check_output_intervals(scene.output, scene.time.dt, "time.dt");
    if (!scene.output.snapshot_times.empty() && scene.output.snapshot_times.back() > scene.time.end_time) {
        const auto output = root.table("output", "output");
        const std::vector<double>& t = scene.output.snapshot_times;
        std::size_t k = 0;
        while (t[k] <= scene.time.end_time) ++k;
        output->fail("snapshot_times",
                     "element " + std::to_string(k) + " of 'snapshot_times' (" + format_number(t[k]) +
                         " s) lies after time.end_time = " + format_number(scene.time.end_time) + " s",
                     "list times from 0 to time.end_time, or run longer (time.end_time)");
    }

    // Every pair of materials that can touch needs coefficients: particle-particle among all particle
    // materials, particle-wall between each particle material and each wall material.
    struct Source {
        std::string material, what;
        SourceLocation where;
    };
    std::vector<Source> particles, walls;
    for (std::size_t i = 0; i < scene.insertions.size(); ++i)
        particles.push_back(
            {scene.insertions[i].material, "[[insertion]] " + std::to_string(i), scene.insertions[i].where});
    for (std::size_t i = 0; i < scene.imports.size(); ++i)
        particles.push_back({scene.imports[i].material, "[[import]] " + std::to_string(i), scene.imports[i].where});
    bool any_walls = false;
    for (int k = 0; k < 3; ++k) any_walls = any_walls || scene.box.boundary[k] == domain::Boundary::walls;
    if (any_walls) walls.push_back({scene.wall_material, "the plane walls of [domain]", scene.box_where});
    for (const auto& m : scene.meshes) walls.push_back({m.material, "[[mesh]] '" + m.name + "'", m.where});

    for (std::size_t i = 0; i < particles.size(); ++i) {
        const Source& p = particles[i];
        for (std::size_t j = 0; j <= i; ++j) {
            const Source& q = particles[j];
            if (!has_pair(scene, p.material, q.material))
                throw InputError(p.where, "interactions",
                                 "no [[interactions]] entry for the material pair ('" + q.material + "', '" +
                                     p.material + "'): particles of " +
                                     (i == j ? p.what + " touch each other" : q.what + " and " + p.what + " can touch"),
                                 pair_fix(q.material, p.material));
        }
        for (const Source& w : walls)
            if (!has_pair(scene, p.material, w.material))
                throw InputError(w.where.file.empty() ? p.where : w.where, "interactions",
                                 "no [[interactions]] entry for the material pair ('" + p.material + "', '" +
                                     w.material + "'): particles of " + p.what + " touch " + w.what,
                                 pair_fix(p.material, w.material));
    }
}

}  // namespace screwdem::scene::detail

namespace screwdem::scene {

void check_output_intervals(const OutputSpec& output, double dt, const std::string& dt_key) {
    const std::pair<const char*, double> intervals[] = {{"output.snapshot_interval", output.snapshot_interval},
                                                        {"output.timeseries_interval", output.timeseries_interval},
                                                        {"output.checkpoint_interval", output.checkpoint_interval}};
    for (const auto& [key, value] : intervals) {
        if (!(value > 0.0) || value >= dt) continue;
        SourceLocation where = output.where;
        for (const auto& [k, w] : output.interval_where)
            if (k == key) where = w;
        std::ostringstream what, fix;
        what.precision(6);
        fix.precision(6);
        what << key << " = " << value << " s is below the time step dt = " << dt << " s (" << dt_key
             << "): the run would have to write more than once per step";
        fix << "give an interval >= dt (e.g. " << 100 * dt << " s for every 100 steps), or 0 for the default";
        throw InputError(where, key, what.str(), fix.str());
    }
}

}  // namespace screwdem::scene
