#include "setup_stages.hpp"

#include <algorithm>
#include <filesystem>
#include <iostream>
#include <sstream>

#include "contact_inputs.hpp"
#include "dynamics.hpp"
#include "screwdem/core/parallel_thresholds.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/io/particle_import.hpp"
#include "screwdem/sim/dense_fill.hpp"
#include "sim_state.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::sim {

namespace {

/// Smallest radius a size distribution can produce [m].
double smallest_radius(const scene::SizeDistribution& d) {
    using K = scene::SizeDistribution::Kind;
    switch (d.kind) {
        case K::monodisperse: return d.radius;
        case K::bidisperse:
            return d.fraction2 >= 1.0 ? d.radius2 : (d.fraction2 <= 0.0 ? d.radius : std::min(d.radius, d.radius2));
        default: return d.min_radius > 0 ? d.min_radius : d.mean_radius;
    }
}

std::string resolve_path(const std::string& case_file, const std::string& path) {
    const std::filesystem::path p(path);
    if (p.is_absolute() || case_file.empty()) return path;
    return (std::filesystem::path(case_file).parent_path() / p).string();
}

void import_particles(SimState& s, const scene::ImportSpec& spec) {
    const io::ImportedParticles in = io::read_particle_file(resolve_path(s.scene.source_file, spec.file), spec.format);
    const std::uint32_t mat = s.table.index_of(spec.material, spec.where);
    const double material_density = s.table.materials()[mat].density;
    for (const auto& q : in.particles) {
        const double rho = spec.density > 0 ? spec.density : (q.density > 0 ? q.density : material_density);
        if (!(q.radius > 0))
            throw InputError(spec.where, "import.file",
                             "particle " + std::to_string(q.id) + " of '" + spec.file + "' has radius " +
                                 std::to_string(q.radius),
                             "fix the particle file");
        if (!s.box.contains(q.position))
            throw InputError(spec.where, "import.file",
                             "particle " + std::to_string(q.id) + " of '" + spec.file + "' at (" +
                                 std::to_string(q.position.x) + ", " + std::to_string(q.position.y) + ", " +
                                 std::to_string(q.position.z) + ") m lies outside the domain",
                             "enlarge [domain] lo/hi or remove the particle from the file");
        s.store.add(s.next_id++, s.box.wrap(q.position), q.velocity, q.angular_velocity, q.radius, rho, mat);
        ++s.inserted;
    }
}

/// Refuses a dt far below any useful resolution or above the stability limit.
void check_time_step(const scene::Scene& scene, const TimeScales& ts) {
    const double t_rayleigh = ts.rayleigh_time, dt = ts.dt;
    const char* key = scene.time.dt > 0 ? "time.dt" : "time.rayleigh_fraction";
    if (t_rayleigh < 1e300 && !(dt >= 1e-12 * t_rayleigh)) {
        // Far below any useful resolution (0.05–0.3 t_R is usual): such a dt is a typo, and as
        // small as 5e-324 s it made end_time / dt overflow the step count.
        std::ostringstream msg, fix;
        msg << "time step " << dt << " s is below 1e-12 x the Rayleigh time " << t_rayleigh
            << " s (dt/t_R = " << dt / t_rayleigh << ")";
        fix << "use dt = 0.05 to 0.3 t_R, e.g. time.dt = " << 0.1 * t_rayleigh << " (or time.rayleigh_fraction = 0.1)";
        throw InputError(scene.time.where, key, msg.str(), fix.str());
    }
    if (dt > ts.stability_limit) {
        std::ostringstream msg, fix;
        msg << "time step " << dt << " s is above the stability limit " << ts.stability_limit << " s (0.2 x contact time "
            << ts.contact_time << " s at time.max_impact_speed = " << scene.time.max_impact_speed
            << " m/s; 0.5 x Rayleigh time " << t_rayleigh << " s)";
        fix << "set time.dt <= " << ts.stability_limit
            << " (or time.rayleigh_fraction <= " << ts.stability_limit / t_rayleigh << "), or soften the material";
        throw InputError(scene.time.where, key, msg.str(), fix.str());
    }
}

/// A fill block of the case (random sequential or dense), placed now.
void fill(SimState& s, std::size_t k, std::uint32_t mat, double rho, const ClearancePredicate& clear) {
    const auto& ins = s.scene.insertions[k];
    std::mt19937_64 rng(ins.seed);
    if (ins.method != scene::InsertionSpec::Method::dense) {
        s.inserted += fill_region(s.store, ins, mat, rho, s.box, clear, s.next_id, rng).inserted;
        return;
    }
    const auto rep = dense_fill(s.store, ins, mat, rho, s.box, mesh_world_triangles(s), clear, s.scene.gravity,
                                s.next_id, rng);
    s.inserted += rep.inserted;
    s.fill_summaries.push_back({k, rep.inserted, rep.volume_fraction, rep.max_overlap_ratio, rep.free_volume});
    std::string solids;
    for (std::size_t w = 0; w < s.mesh_solids.size(); ++w)
        if (s.mesh_solids[w]) solids += (solids.empty() ? "" : ", ") + s.meshes[w].wall.name();
    std::cerr << "dense fill " << k << ": " << rep.inserted << " particles, solid fraction " << rep.volume_fraction
              << " of the region's free volume " << rep.free_volume << " +- " << rep.free_volume_error << " m^3 (region "
              << rep.region_volume << " m^3 less the closed meshes: " << (solids.empty() ? "none" : solids)
              << "), largest overlap " << rep.max_overlap_ratio << " of the radius (tolerance " << ins.overlap_tolerance
              << "), " << rep.growth_steps << " growth steps, " << rep.iterations << " relaxation iterations\n";
}

/// Refuses a rate insertion that could never insert what it promises.
void check_rate_insertion(const SimState& s, const scene::InsertionSpec& ins, double rho,
                          const ClearancePredicate& clear, bool restart) {
    // A region that can never place a particle (outside the domain, inside a solid) would
    // make the rate insertion silently insert nothing.
    constexpr std::uint64_t trials = 1000;
    if (!restart && clear_trial_positions(ins, s.box, clear, trials) == 0)
        throw InputError(ins.where, "insertion.region",
                         "the rate insertion region yields no particle: 0 of " + std::to_string(trials) +
                             " random positions hold a particle of the largest radius inside the domain and clear "
                             "of the meshes",
                         "move or enlarge the region (it must lie in [domain] and outside closed meshes)");
    if (!(ins.level_mass > 0.0)) return;
    // A target the region cannot hold keeps the valve open for ever: a constant-rate supply in
    // disguise. Random close packing (0.64) bounds any fill of the region.
    const double capacity = 0.64 * rho * ins.level_region.volume();
    if (ins.level_mass > capacity)
        throw InputError(ins.where, "insertion.level_mass",
                         "level_mass " + std::to_string(ins.level_mass) +
                             " kg cannot be reached: level_region holds at most " + std::to_string(capacity) +
                             " kg of particles (solid fraction 0.64 x density " + std::to_string(rho) +
                             " kg/m^3 x region volume " + std::to_string(ins.level_region.volume()) + " m^3)",
                         "lower level_mass (a hopper heap is near solid fraction 0.6 at most), or enlarge "
                         "level_region");
}

}  // namespace

void scene_stage(SimState& s, const scene::Scene& scene) {
    s.scene = scene;
    s.box = scene.box;
    s.table = interaction_table_of(scene);
    s.effects = effects_of(scene, s.table);
    s.rng.seed(0x5eed5c3e3dULL);
    for (int a = 0; a < 3; ++a) s.has_box_walls |= s.box.boundary[a] == domain::Boundary::walls;
    if (s.has_box_walls) s.wall_material = s.table.index_of(scene.wall_material, scene.box_where);
}

void import_stage(SimState& s) {
    for (const auto& imp : s.scene.imports) import_particles(s, imp);
}

void radii_stage(SimState& s, const SetupRadii* recorded) {
    double r_min = 1e300, r_max = 0.0, r_mean = 0.0;
    if (recorded) {
        r_min = recorded->min;
        r_max = recorded->max;
        r_mean = recorded->mean;
    } else {
        double r_mean_sum = 0.0;
        std::size_t r_mean_n = 0;
        for (double r : s.store.radius) {
            r_min = std::min(r_min, r);
            r_max = std::max(r_max, r);
            r_mean_sum += r;
            ++r_mean_n;
        }
        for (const auto& ins : s.scene.insertions) {
            const SizeSampler sizes(ins.size);
            r_min = std::min(r_min, smallest_radius(ins.size));
            r_max = std::max(r_max, sizes.max_radius());
            r_mean_sum += sizes.mean_radius();
            ++r_mean_n;
        }
        if (r_mean_n == 0)
            throw InputError({s.scene.source_file}, "insertion", "the case has no particles",
                             "add an [[insertion]] or [[import]] block");
        r_mean = r_mean_sum / static_cast<double>(r_mean_n);
    }
    s.setup_min_radius = r_min;
    s.setup_max_radius = r_max;
    s.setup_mean_radius = r_mean;
    s.skin = s.scene.neighbour.skin > 0 ? s.scene.neighbour.skin : 0.2 * r_mean;  // 0.1 d
}

TimeScales time_step_stage(const scene::Scene& scene, const contact::InteractionTable& table, double r_min,
                           std::int64_t wall_material) {
    // Rayleigh time: Li et al. 2005; contact time: Johnson 1985 (Hertz), π / ω_d (linear spring).
    double t_rayleigh = 1e300, t_contact = 1e300;
    const bool hertz = scene.contact.normal == scene::NormalModel::hertz;
    for (std::uint32_t m = 0; m < table.material_count(); ++m) {
        const auto& mat = table.materials()[m];
        const auto& pc = table.pair(m, m);
        if (!pc.defined) continue;
        t_rayleigh = std::min(t_rayleigh, contact::rayleigh_time(mat, r_min));
        const double mass = particles::sphere_mass(r_min, mat.density);
        const double v = scene.time.max_impact_speed;
        if (hertz) {
            t_contact = std::min(t_contact, contact::hertz_contact_time(0.5 * mass, 0.5 * r_min, pc.youngs_eff, v));
            if (wall_material >= 0) {
                const auto& pw = table.pair(m, static_cast<std::uint32_t>(wall_material));
                if (pw.defined)
                    t_contact = std::min(t_contact, contact::hertz_contact_time(mass, r_min, pw.youngs_eff, v));
            }
        } else {
            t_contact = std::min(t_contact,
                                 contact::linear_contact_time(0.5 * mass, pc.normal_stiffness, pc.restitution));
        }
    }
    TimeScales ts;
    ts.rayleigh_time = t_rayleigh;
    ts.contact_time = t_contact;
    // Stability limit: a collision must span at least 5 steps (velocity Verlet is unstable for
    // ω dt > 2, i.e. dt > 0.64 t_c, and inaccurate well before), and dt ≤ 0.5 t_Rayleigh so that
    // elastic waves are resolved (common DEM practice: 0.1–0.4 t_R, O'Sullivan 2011 §3.8).
    ts.stability_limit = std::min(0.2 * t_contact, hertz ? 0.5 * t_rayleigh : 1e300);
    ts.dt = scene.time.dt > 0 ? scene.time.dt : scene.time.rayleigh_fraction * t_rayleigh;
    check_time_step(scene, ts);
    return ts;
}

void insertion_stage(SimState& s, bool restart) {
    const ClearancePredicate clear = mesh_clearance(s);
    for (std::size_t k = 0; k < s.scene.insertions.size(); ++k) {
        const auto& ins = s.scene.insertions[k];
        const std::uint32_t mat = s.table.index_of(ins.material, ins.where);
        const double rho = s.table.materials()[mat].density;
        if (ins.kind == scene::InsertionSpec::Kind::fill) {
            if (!restart) fill(s, k, mat, rho, clear);
            continue;
        }
        check_rate_insertion(s, ins, rho, clear, restart);
        s.rate_inserters.emplace_back(ins, mat, rho);
    }
}

void threads_stage(SimState& s, int threads, std::size_t present) {
#ifdef SCREWDEM_HAVE_OPENMP
    // Automatic thread count: below a few thousand particles a step lasts a fraction of a
    // millisecond and the fork/join of every parallel stage costs more than it saves (measured on
    // the 2-core CI machine; much worse when the machine is shared), so small scenes run serially.
    // A given count was made current before the first stage (the fills run with it).
    if (threads <= 0) {
        const std::size_t expected = present + (s.rate_inserters.empty() ? 0 : present);
        omp_set_num_threads(expected < core::parallel_min_scene_particles ? 1 : omp_get_num_procs());
    }
    s.threads = omp_get_max_threads();
#else
    (void)threads;
    (void)present;
#endif
    // Rate insertion runs every ~1 ms of simulated time: often enough for a steady feed, rare
    // enough that its O(N) overlap grid costs nothing per step.
    s.insert_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(1e-3 / s.dt()));
    s.remover = Remover(s.scene.outlets);
}

void first_build_stage(SimState& s, bool record_contacts) {
    s.neighbours = std::make_unique<neighbour::VerletNeighbours>(s.box, s.skin, s.setup_max_radius);
    // Per-particle skins by speed (VerletNeighbours): the same contacts, fewer rebuilds when a few
    // particles fly fast. Without box walls nothing else relies on the skin as a bound of each
    // particle's displacement (mesh rows check themselves).
    s.neighbours->set_kinematic_skins(true);
    s.neighbours->track_wall_margin(s.has_box_walls);
    s.next_sort_step = s.scene.neighbour.sort_every;
    s.dynamics = make_dynamics(s);

    // Imported or generated packings come in any slot order; sort them once before the first
    // build so that the first sort_every steps run in cell order too (no history to carry yet).
    if (s.scene.neighbour.sort_every > 0 && s.store.size() > 0) s.store.permute(s.neighbours->cell_order(s.store));
    for (auto& x : s.store.position) x = s.box.wrap(x);
    s.neighbours->build(s.store, s.list);
    s.meshes.rebuild(s.store, s.skin, s.step);
    s.dynamics->after_rebuild(s, {}, {});
    // A run whose snapshots hold contact lists has those of step 0 recorded by this evaluation
    // (recording leaves the forces as they are: docs/output.md, "Reproducibility").
    s.record_contacts = record_contacts;
    s.last_stats = evaluate_at_rest(s);
    s.record_contacts = false;
}

contact::ContactStats evaluate_at_rest(SimState& s) {
    const io::MeshHistory kept = s.meshes.size() > 0 ? export_mesh_history(s.meshes) : io::MeshHistory{};
    const contact::ContactStats st = s.dynamics->forces_at_rest(s, s.last_wall_stats);
    if (s.meshes.size() > 0) import_mesh_history(s.meshes, kept, s.scene.source_file);
    return st;
}

}  // namespace screwdem::sim
