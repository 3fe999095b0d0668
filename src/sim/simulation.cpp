#include "screwdem/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <iostream>
#include <sstream>
#include <unordered_map>

#include "dynamics.hpp"
#include "screwdem/contact/effects.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/integrate/velocity_verlet.hpp"
#include "screwdem/geometry/solid_inside.hpp"
#include "screwdem/geometry/mesh_command.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/validation.hpp"
#include "screwdem/io/particle_import.hpp"
#include "screwdem/neighbour/locality.hpp"
#include "screwdem/sim/dense_fill.hpp"
#include "screwdem/walls/closest_point.hpp"
#include "sim_state.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::sim {

struct Simulation::Impl : SimState {
    bool want_energy = false;
};

namespace {

contact::ContactStats evaluate_at_rest(SimState& s);

/// Smallest radius a size distribution can produce [m].
double smallest_radius(const scene::SizeDistribution& d) {
    using K = scene::SizeDistribution::Kind;
    switch (d.kind) {
        case K::monodisperse: return d.radius;
        case K::bidisperse: return d.fraction2 >= 1.0 ? d.radius2 : (d.fraction2 <= 0.0 ? d.radius : std::min(d.radius, d.radius2));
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
            throw InputError(spec.where, "import.file", "particle " + std::to_string(q.id) + " of '" + spec.file +
                             "' has radius " + std::to_string(q.radius), "fix the particle file");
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
        throw InputError(spec.where, "mesh.file", what, "repair the mesh (e.g. remove degenerate and duplicate faces) or "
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
    w << "mesh '" << wall.name() << "'" << (spec.file.empty() ? "" : " (" + spec.file + ")") << ": " << dropped << " of "
      << dropped + wall.triangle_count() << " triangles dropped as degenerate (area below " << walls::degenerate_area_ratio
      << " x its longest edge^2, or a repeated vertex)";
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

/// True when a sphere (x, r) touches no mesh wall and its centre is inside no closed mesh (for
/// insertion). Looks only at the triangles binned near x, so insertion stays O(attempts) rather
/// than O(attempts × triangles); the inside test (an AABB ray query) runs only for spheres that
/// touch no surface, the only ones it can still reject.
bool clear_of_meshes(const walls::WallSet<walls::MeshContactHistory>& set,
                     const std::vector<std::optional<geometry::SolidInsideTest>>& solids, const Vec3& x, double r) {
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
    for (std::size_t w = 0; w < solids.size(); ++w)
        if (solids[w] && solids[w]->contains(set[w].wall.pose().to_body(x))) return false;
    return true;
}

/// The mesh walls' triangles in the world frame at their current pose (for the dense fill).
std::vector<walls::TriangleGeometry> world_triangles(const walls::WallSet<walls::MeshContactHistory>& set) {
    std::vector<walls::TriangleGeometry> out;
    for (std::size_t w = 0; w < set.size(); ++w) {
        const auto& pose = set[w].wall.pose();
        for (const auto& t : set[w].wall.geometry())
            out.push_back(walls::make_triangle_geometry(pose.to_world(t.a), pose.to_world(t.a + t.ab), pose.to_world(t.a + t.ac)));
    }
    return out;
}

}  // namespace

Simulation::Simulation(const scene::Scene& scene, int threads) : impl_(std::make_unique<Impl>()) {
    setup(scene, threads, nullptr);
}

Simulation::Simulation(const scene::Scene& scene, int threads, const io::Checkpoint& restart)
    : impl_(std::make_unique<Impl>()) {
    const bool has_radii = restart.accumulators.count("setup.min_radius") && restart.accumulators.count("setup.max_radius") &&
                           restart.accumulators.count("setup.mean_radius");
    setup(scene, threads, has_radii ? &restart : nullptr);
}

void Simulation::setup(const scene::Scene& scene, int threads, const io::Checkpoint* restart) {
#ifdef SCREWDEM_HAVE_OPENMP
    if (threads > 0) omp_set_num_threads(threads);
#else
    (void)threads;
#endif
    Impl& s = *impl_;
    s.scene = scene;
    s.box = scene.box;
    s.table = contact::InteractionTable(scene);
    s.effects = contact::effects_of(scene, s.table);
    s.rng.seed(0x5eed5c3e3dULL);
    for (int a = 0; a < 3; ++a) s.has_box_walls |= s.box.boundary[a] == domain::Boundary::walls;
    if (s.has_box_walls) s.wall_material = s.table.index_of(scene.wall_material, scene.box_where);

    // Particles: imports, then fills (each with its own seed so adding a block does not change
    // others). A restart takes its particles from the checkpoint, and the radii from its record.
    double r_min = 1e300, r_max = 0.0, r_mean = 0.0;
    if (restart) {
        r_min = restart->accumulators.at("setup.min_radius");
        r_max = restart->accumulators.at("setup.max_radius");
        r_mean = restart->accumulators.at("setup.mean_radius");
    } else {
        for (const auto& imp : scene.imports) import_particles(s, imp);
        double r_mean_sum = 0.0;
        std::size_t r_mean_n = 0;
        for (double r : s.store.radius) { r_min = std::min(r_min, r); r_max = std::max(r_max, r); r_mean_sum += r; ++r_mean_n; }
        for (const auto& ins : scene.insertions) {
            const SizeSampler sizes(ins.size);
            r_min = std::min(r_min, smallest_radius(ins.size));
            r_max = std::max(r_max, sizes.max_radius());
            r_mean_sum += sizes.mean_radius();
            ++r_mean_n;
        }
        if (r_mean_n == 0)
            throw InputError({scene.source_file}, "insertion", "the case has no particles",
                             "add an [[insertion]] or [[import]] block");
        r_mean = r_mean_sum / static_cast<double>(r_mean_n);
    }
    s.setup_min_radius = r_min;
    s.setup_max_radius = r_max;
    s.setup_mean_radius = r_mean;

    // Time scales and the time step (Rayleigh time: Li et al. 2005; contact time: Johnson 1985).
    double t_rayleigh = 1e300, t_contact = 1e300;
    for (std::uint32_t m = 0; m < s.table.material_count(); ++m) {
        const auto& mat = s.table.materials()[m];
        const auto& pc = s.table.pair(m, m);
        if (!pc.defined) continue;
        t_rayleigh = std::min(t_rayleigh, contact::rayleigh_time(mat, r_min));
        const double mass = particles::sphere_mass(r_min, mat.density);
        const double v = scene.time.max_impact_speed;
        if (scene.contact.normal == scene::NormalModel::hertz) {
            t_contact = std::min(t_contact, contact::hertz_contact_time(0.5 * mass, 0.5 * r_min, pc.youngs_eff, v));
            if (s.has_box_walls) {
                const auto& pw = s.table.pair(m, s.wall_material);
                if (pw.defined) t_contact = std::min(t_contact, contact::hertz_contact_time(mass, r_min, pw.youngs_eff, v));
            }
        } else {
            t_contact = std::min(t_contact, contact::linear_contact_time(0.5 * mass, pc.normal_stiffness, pc.restitution));
        }
    }
    s.scales.rayleigh_time = t_rayleigh;
    s.scales.contact_time = t_contact;
    // Stability limit: a collision must span at least 5 steps (velocity Verlet is unstable for
    // ω dt > 2, i.e. dt > 0.64 t_c, and inaccurate well before), and dt ≤ 0.5 t_Rayleigh so that
    // elastic waves are resolved (common DEM practice: 0.1–0.4 t_R, O'Sullivan 2011 §3.8).
    s.scales.stability_limit = std::min(0.2 * t_contact, scene.contact.normal == scene::NormalModel::hertz ? 0.5 * t_rayleigh : 1e300);
    s.dt = scene.time.dt > 0 ? scene.time.dt : scene.time.rayleigh_fraction * t_rayleigh;
    s.scales.dt = s.dt;
    if (t_rayleigh < 1e300 && !(s.dt >= 1e-12 * t_rayleigh)) {
        // Far below any useful resolution (0.05–0.3 t_R is usual): such a dt is a typo, and as
        // small as 5e-324 s it made end_time / dt overflow the step count.
        std::ostringstream msg, fix;
        msg << "time step " << s.dt << " s is below 1e-12 x the Rayleigh time " << t_rayleigh << " s (dt/t_R = "
            << s.dt / t_rayleigh << ")";
        fix << "use dt = 0.05 to 0.3 t_R, e.g. time.dt = " << 0.1 * t_rayleigh << " (or time.rayleigh_fraction = 0.1)";
        throw InputError(scene.time.where, scene.time.dt > 0 ? "time.dt" : "time.rayleigh_fraction", msg.str(), fix.str());
    }
    if (s.dt > s.scales.stability_limit) {
        std::ostringstream msg, fix;
        msg << "time step " << s.dt << " s is above the stability limit " << s.scales.stability_limit
            << " s (0.2 x contact time " << t_contact << " s at time.max_impact_speed = " << scene.time.max_impact_speed
            << " m/s; 0.5 x Rayleigh time " << t_rayleigh << " s)";
        fix << "set time.dt <= " << s.scales.stability_limit << " (or time.rayleigh_fraction <= "
            << s.scales.stability_limit / t_rayleigh << "), or soften the material";
        throw InputError(scene.time.where, scene.time.dt > 0 ? "time.dt" : "time.rayleigh_fraction", msg.str(), fix.str());
    }
    s.params = contact::law_params(scene.contact, s.dt);

    const double skin = scene.neighbour.skin > 0 ? scene.neighbour.skin : 0.2 * r_mean;  // 0.1 d
    s.skin = skin;
    for (const auto& m : scene.meshes) {
        TriangleMesh mesh = mesh_of(m, &std::cerr);
        // Only insertion needs the inside test; a restart inserts nothing before its first step.
        const bool inserts = std::any_of(scene.insertions.begin(), scene.insertions.end(), [&](const auto& ins) {
            return !restart || ins.kind != scene::InsertionSpec::Kind::fill;
        });
        s.mesh_solids.push_back(inserts ? geometry::SolidInsideTest::of_closed(mesh) : std::nullopt);
        if (s.mesh_solids.back())
            std::cerr << "note: mesh '" << (m.name.empty() ? mesh.name : m.name)
                      << "' bounds a solid (closed, normals outward): insertion keeps particle centres out of it\n";
        const std::size_t k = s.meshes.add(
            walls::MeshWall(std::move(mesh), s.table.index_of(m.material, m.where), motion_of(m)), 2.0 * (r_max + skin));
        warn_dropped_triangles(s.meshes[k].wall, m);
        if (m.stress_axial_bins > 0) {
            walls::StressBinning b;
            b.axis_point = m.stress_axis_point;
            b.axis_direction = m.stress_axis_direction;
            const Vec3 a = normalized(m.stress_axis_direction);
            b.reference_direction = std::fabs(a.y) < 0.9 ? Vec3{0, 1, 0} : Vec3{0, 0, 1};
            b.axial_min = m.stress_axial_min;
            b.axial_max = m.stress_axial_max;
            b.axial_bins = static_cast<int>(m.stress_axial_bins);
            b.angular_bins = static_cast<int>(m.stress_angular_bins);
            s.meshes.bin_stress(k, b);
        }
    }
    const ClearancePredicate clear = s.meshes.size() == 0 ? ClearancePredicate{}
                                                          : ClearancePredicate([&s](const Vec3& x, double r) {
                                                                return clear_of_meshes(s.meshes, s.mesh_solids, x, r);
                                                            });

    for (std::size_t k = 0; k < scene.insertions.size(); ++k) {
        const auto& ins = scene.insertions[k];
        const std::uint32_t mat = s.table.index_of(ins.material, ins.where);
        const double rho = s.table.materials()[mat].density;
        if (ins.kind == scene::InsertionSpec::Kind::fill && ins.method == scene::InsertionSpec::Method::dense) {
            if (restart) continue;
            std::mt19937_64 rng(ins.seed);
            const auto rep = dense_fill(s.store, ins, mat, rho, s.box, world_triangles(s.meshes), clear, scene.gravity,
                                        s.next_id, rng);
            s.inserted += rep.inserted;
            s.fill_summaries.push_back({k, rep.inserted, rep.volume_fraction, rep.max_overlap_ratio, rep.free_volume});
            std::string solids;
            for (std::size_t w = 0; w < s.mesh_solids.size(); ++w)
                if (s.mesh_solids[w]) solids += (solids.empty() ? "" : ", ") + s.meshes[w].wall.name();
            std::cerr << "dense fill " << k << ": " << rep.inserted << " particles, solid fraction " << rep.volume_fraction
                      << " of the region's free volume " << rep.free_volume << " +- " << rep.free_volume_error
                      << " m^3 (region " << rep.region_volume
                      << " m^3 less the closed meshes: " << (solids.empty() ? "none" : solids) << "), largest overlap " << rep.max_overlap_ratio << " of the radius (tolerance "
                      << ins.overlap_tolerance << "), " << rep.growth_steps << " growth steps, " << rep.iterations
                      << " relaxation iterations\n";
        } else if (ins.kind == scene::InsertionSpec::Kind::fill) {
            if (restart) continue;
            std::mt19937_64 rng(ins.seed);
            const auto rep = fill_region(s.store, ins, mat, rho, s.box, clear, s.next_id, rng);
            s.inserted += rep.inserted;
        } else {
            // A region that can never place a particle (outside the domain, inside a solid) would
            // make the rate insertion silently insert nothing.
            constexpr std::uint64_t trials = 1000;
            if (!restart && clear_trial_positions(ins, s.box, clear, trials) == 0)
                throw InputError(ins.where, "insertion.region",
                                 "the rate insertion region yields no particle: 0 of " + std::to_string(trials) +
                                     " random positions hold a particle of the largest radius inside the domain and clear "
                                     "of the meshes",
                                 "move or enlarge the region (it must lie in [domain] and outside closed meshes)");
            if (ins.level_mass > 0.0) {
                // A target the region cannot hold keeps the valve open for ever: a constant-rate
                // supply in disguise. Random close packing (0.64) bounds any fill of the region.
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
            s.rate_inserters.emplace_back(ins, mat, rho);
        }
    }
    // Rate insertion runs every ~1 ms of simulated time: often enough for a steady feed, rare
    // enough that its O(N) overlap grid costs nothing per step.
#ifdef SCREWDEM_HAVE_OPENMP
    // Automatic thread count: below a few thousand particles a step lasts a fraction of a
    // millisecond and the fork/join of every parallel stage costs more than it saves (measured on
    // the 2-core CI machine; much worse when the machine is shared), so small scenes run serially.
    if (threads <= 0) {
        const std::size_t present = restart ? restart->particles.size() : s.store.size();
        const std::size_t expected = present + (s.rate_inserters.empty() ? 0 : present);
        omp_set_num_threads(expected < 5000 ? 1 : omp_get_num_procs());
    }
    s.threads = omp_get_max_threads();
#endif
    s.insert_every = std::max<std::uint64_t>(1, static_cast<std::uint64_t>(1e-3 / s.dt));
    s.remover = Remover(scene.outlets);

    s.neighbours = std::make_unique<neighbour::VerletNeighbours>(s.box, skin, r_max);
    // Per-particle skins by speed (VerletNeighbours): the same contacts, fewer rebuilds when a few
    // particles fly fast. Without box walls nothing else relies on the skin as a bound of each
    // particle's displacement (mesh rows check themselves).
    s.neighbours->set_kinematic_skins(true);
    s.neighbours->track_wall_margin(s.has_box_walls);
    s.next_sort_step = scene.neighbour.sort_every;
    s.dynamics = make_dynamics(s);

    // Imported or generated packings come in any slot order; sort them once before the first
    // build so that the first sort_every steps run in cell order too (no history to carry yet).
    if (scene.neighbour.sort_every > 0 && s.store.size() > 0) s.store.permute(s.neighbours->cell_order(s.store));
    for (auto& x : s.store.position) x = s.box.wrap(x);
    s.neighbours->build(s.store, s.list);
    s.meshes.rebuild(s.store, s.skin, s.step);
    s.dynamics->after_rebuild(s, {}, {});
    // A run whose snapshots hold contact lists has those of step 0 recorded by this evaluation
    // (recording leaves the forces as they are: docs/output.md, "Reproducibility").
    s.record_contacts = scene.output.snapshot_contacts && restart == nullptr;
    s.last_stats = evaluate_at_rest(s);
    s.record_contacts = false;
}

Simulation::~Simulation() = default;

SimState& Simulation::state() { return *impl_; }

namespace {

/// Full rebuild; with allow_sort the particles are sorted by cell first when a locality check is
/// due and finds locality decayed (sort_now), or by `sort_order` when the caller already decided.
void rebuild(SimState& s, bool allow_sort, std::vector<std::uint32_t>* sort_order = nullptr);

/// At the first rebuild at or after next_sort_step: whether the particles are to be sorted by cell
/// now (neighbour/locality.hpp: far pairs of `list` beyond what the sorted order gives). `order`
/// receives the cell order when they are. The next check is sort_every steps later either way.
/// A list that no longer numbers the current slots (`list_ids`, the ids by slot it was made for,
/// differ from the store's: slots changed since) cannot be measured: the check stays due. Every
/// input is state a restart reproduces (the list's pairs, the positions, next_sort_step), so a
/// restarted run sorts at the same steps.
bool sort_now(SimState& s, const neighbour::NeighbourList& list, const std::vector<std::uint64_t>& list_ids,
              std::vector<std::uint32_t>& order) {
    const std::uint32_t every = s.scene.neighbour.sort_every;
    if (every == 0 || s.step < s.next_sort_step) return false;
    const neighbour::LocalityPolicy policy;
    if (s.store.size() <= policy.window) {  // no pair can be far (locality.hpp)
        s.next_sort_step = s.step + every;
        return false;
    }
    if (list.offset.size() != s.store.size() + 1 || list_ids != s.store.id) return false;
    std::vector<std::uint32_t> o = s.neighbours->cell_order(s.store);
    const neighbour::Locality l = neighbour::measure_locality(list, o, policy);
    s.next_sort_step = s.step + every;
    if (!l.decayed) return false;
    order = std::move(o);
    return true;
}

/// Old slot (at the last neighbour build) of each slot now, no_old_slot for inserted particles.
std::vector<std::uint32_t> old_slots(const std::vector<std::uint64_t>& old_ids, const std::vector<std::uint64_t>& ids) {
    std::vector<std::uint32_t> old_slot(ids.size());
    if (ids == old_ids) {
        for (std::size_t k = 0; k < old_slot.size(); ++k) old_slot[k] = static_cast<std::uint32_t>(k);
        return old_slot;
    }
    std::unordered_map<std::uint64_t, std::uint32_t> slot_of;
    slot_of.reserve(old_ids.size());
    for (std::size_t k = 0; k < old_ids.size(); ++k) slot_of.emplace(old_ids[k], static_cast<std::uint32_t>(k));
    for (std::size_t k = 0; k < old_slot.size(); ++k) {
        const auto it = slot_of.find(ids[k]);
        old_slot[k] = it == slot_of.end() ? walls::no_old_slot : it->second;
    }
    return old_slot;
}

/// After insertions or removals: the lists follow the slots without a rebuild when they can
/// (VerletNeighbours::follow_slots: the list a build at the reference positions would give, so a
/// restart, which repeats that build, continues exactly). Box walls keep their full rebuild: their
/// candidates are taken at the build positions.
void follow_slots(SimState& s) {
    neighbour::NeighbourList old_list = s.list;
    std::vector<std::uint64_t> old_ids = s.neighbours->ids_at_build();
    if (s.has_box_walls || !s.neighbours->follow_slots(s.store, s.list)) {
        rebuild(s, true);
        return;
    }
    if (s.meshes.size() > 0) {
        s.meshes.follow_slots(old_slots(old_ids, s.store.id), s.step);
        s.meshes.refresh(s.store, s.skin, s.threads);
    }
    s.dynamics->after_rebuild(s, old_list, old_ids, nullptr);
}

void rebuild(SimState& s, bool allow_sort, std::vector<std::uint32_t>* sort_order) {
    neighbour::NeighbourList old_list = std::move(s.list);
    std::vector<std::uint64_t> old_ids = s.neighbours->ids_at_build();
    std::vector<std::uint32_t> order;  // old slot of each new slot, when the sort is the only change
    bool only_permuted = false;
    if (allow_sort) {
        if (sort_order != nullptr && !sort_order->empty()) order = std::move(*sort_order);
        if (!order.empty() || sort_now(s, old_list, old_ids, order)) {
            only_permuted = s.store.id == old_ids;  // no insertion or removal since the last build
            s.store.permute(order);
            ++s.sort_count;
        }
    }
    if (s.box.any_periodic())
        for (auto& x : s.store.position) x = s.box.wrap(x);
    s.list = {};
    s.neighbours->build(s.store, s.list);
    s.displacement_bound = 0.0;
    if (s.meshes.size() > 0) {
        // The mesh candidate rows are kept per particle (WallCandidates): they follow the
        // particles to their new slots, and only rows past their allowance are rebuilt.
        s.meshes.follow_slots(only_permuted ? order : old_slots(old_ids, s.store.id), s.step);
        s.meshes.refresh(s.store, s.skin, s.threads);
    }
    s.dynamics->after_rebuild(s, old_list, old_ids, only_permuted ? &order : nullptr);
}


using MeshEntry = walls::WallContactHistory<walls::MeshContactHistory>::Entry;
constexpr std::uint32_t mesh_history_values = 6;  // tangential ξ [m], rolling M_k [N m]

/// Every live mesh-contact entry, particles in increasing id, each particle's entries in list order.
io::MeshHistory export_mesh_history(const walls::WallSet<walls::MeshContactHistory>& meshes) {
    io::MeshHistory h;
    h.values_per_record = mesh_history_values;
    for (std::size_t m = 0; m < meshes.size(); ++m) {
        const auto& store = meshes[m].history;
        for (const std::uint64_t id : store.particle_ids())
            for (const MeshEntry& e : store.entries(id)) {
                h.mesh.push_back(static_cast<std::uint32_t>(m));
                h.particle_id.push_back(id);
                h.triangle.push_back(e.triangle);
                h.patch.push_back(e.patch);
                h.stamp.push_back(e.stamp);
                h.normal.insert(h.normal.end(), {e.normal.x, e.normal.y, e.normal.z});
                const Vec3& t = e.value.tangential;
                const Vec3& r = e.value.rolling;
                h.values.insert(h.values.end(), {t.x, t.y, t.z, r.x, r.y, r.z});
            }
    }
    return h;
}

/// Puts the entries back (after the candidate rebuild of restore(), whose purge would drop them).
/// The case hash does not cover the meshes, so indices are checked against this case's meshes.
void import_mesh_history(walls::WallSet<walls::MeshContactHistory>& meshes, const io::MeshHistory& h,
                         const std::string& case_file) {
    for (std::size_t m = 0; m < meshes.size(); ++m) meshes[m].history.clear();
    const std::size_t n = h.particle_id.size();
    if (n == 0) return;
    const auto refuse = [&](const std::string& what) {
        throw InputError({case_file}, "--restart", "the checkpoint's mesh contact history " + what,
                         "restart with the same case file (and the same mesh files) as the original run");
    };
    if (h.values_per_record != mesh_history_values)
        refuse("has " + std::to_string(h.values_per_record) + " values per record, this build expects " +
               std::to_string(mesh_history_values));
    std::size_t r = 0;
    while (r < n) {
        const std::uint32_t m = h.mesh[r];
        const std::uint64_t id = h.particle_id[r];
        if (m >= meshes.size())
            refuse("names mesh " + std::to_string(m) + " but the case has " + std::to_string(meshes.size()) + " meshes");
        std::vector<MeshEntry> list;
        for (; r < n && h.mesh[r] == m && h.particle_id[r] == id; ++r) {
            if (h.triangle[r] >= meshes[m].wall.triangle_count())
                refuse("names triangle " + std::to_string(h.triangle[r]) + " of mesh " + std::to_string(m) +
                       ", which has " + std::to_string(meshes[m].wall.triangle_count()) + " triangles");
            MeshEntry e;
            e.triangle = h.triangle[r];
            e.patch = h.patch[r];
            e.stamp = h.stamp[r];
            e.normal = {h.normal[3 * r], h.normal[3 * r + 1], h.normal[3 * r + 2]};
            const double* v = &h.values[mesh_history_values * r];
            e.value.tangential = {v[0], v[1], v[2]};
            e.value.rolling = {v[3], v[4], v[5]};
            list.push_back(e);
        }
        meshes[m].history.restore(id, std::move(list));
    }
}

/// The forces of the current state without advancing any contact history (Dynamics::forces_at_rest;
/// the mesh-contact entries are put back as they were, new contacts are created by the next step).
contact::ContactStats evaluate_at_rest(SimState& s) {
    const io::MeshHistory kept = s.meshes.size() > 0 ? export_mesh_history(s.meshes) : io::MeshHistory{};
    const contact::ContactStats st = s.dynamics->forces_at_rest(s, s.last_wall_stats);
    if (s.meshes.size() > 0) import_mesh_history(s.meshes, kept, s.scene.source_file);
    return st;
}

}  // namespace

namespace {

/// Applies a pending closing half kick. `keep_half_step`: save the half-step v and ω first, so that
/// step() can put them back and the trajectory stays the one nobody looked at.
void to_full_step(SimState& s, bool keep_half_step) {
    if (!s.closing_kick_pending || s.observed_at_full_step) return;
    if (keep_half_step) {
        s.half_step_velocity.assign(s.store.velocity.begin(), s.store.velocity.end());
        s.half_step_angular_velocity.assign(s.store.angular_velocity.begin(), s.store.angular_velocity.end());
    }
    integrate::kick(s.store, 0.5 * s.dt, s.scene.gravity, s.effects.gravity, s.dynamics->exerts_torque());
    if (keep_half_step) {
        s.observed_at_full_step = true;
    } else {
        s.closing_kick_pending = false;
    }
}

/// Makes the full-step state the integration state (for changes to the particles and checkpoints).
void settle_at_full_step(SimState& s) {
    if (s.observed_at_full_step) {
        s.observed_at_full_step = false;
        s.closing_kick_pending = false;
        std::vector<Vec3>().swap(s.half_step_velocity);
        std::vector<Vec3>().swap(s.half_step_angular_velocity);
    }
    to_full_step(s, false);
}

}  // namespace

void Simulation::step() {
    Impl& s = *impl_;
#ifdef SCREWDEM_HAVE_OPENMP
    // OpenMP's thread count is one per process: with several simulations alive (the estimate's
    // micro-runs, tests comparing thread counts) each step makes its own simulation's current.
    if (omp_get_max_threads() != s.threads) omp_set_num_threads(s.threads);
#endif
    const double half = 0.5 * s.dt;
    const bool rotation = s.dynamics->exerts_torque();
    if (s.observed_at_full_step) {  // put back the half-step velocities nobody changed
        std::copy(s.half_step_velocity.begin(), s.half_step_velocity.end(), s.store.velocity.begin());
        std::copy(s.half_step_angular_velocity.begin(), s.half_step_angular_velocity.end(),
                  s.store.angular_velocity.begin());
        s.observed_at_full_step = false;
    }
    // Opening half kick, plus last step's closing half kick when it is pending (one kick of dt).
    // The forces are used for the last time here: the same pass zeroes them for this step's sum.
    const double first_kick = s.closing_kick_pending ? s.dt : half;
    s.closing_kick_pending = false;
    // Stage timers (StageTimes): clock reads only, the trajectory does not depend on them.
    StageClock clock;
    s.displacement_bound += s.dt * integrate::kick_drift(s.store, first_kick, s.dt, s.scene.gravity, s.effects.gravity,
                                                         rotation, /*clear_forces=*/true);
    s.time = static_cast<double>(s.step + 1) * s.dt;  // no accumulated round-off in t
    ++s.step;
    s.timing.integration += clock.lap();
    if (s.meshes.size() > 0) {
        s.meshes.move_to(s.time);
        s.timing.walls += clock.lap();
    }

    bool slots_changed = false;
    if (s.remover.active(s.box) && s.remover.apply(s.store, s.box, s.time) > 0) slots_changed = true;
    if (!s.rate_inserters.empty() && s.step % s.insert_every == 0)
        for (auto& ins : s.rate_inserters) {
            const ClearancePredicate clear = s.meshes.size() == 0
                                                 ? ClearancePredicate{}
                                                 : ClearancePredicate([&s](const Vec3& x, double r) {
                                                       return clear_of_meshes(s.meshes, s.mesh_solids, x, r);
                                                   });
            const auto k = ins.step(s.store, s.time, s.box, clear, s.next_id, s.rng);
            s.inserted += k;
            slots_changed |= k > 0;
        }
    s.timing.insertion_outlet += clock.lap();
    // δ1 + δ2 <= 2 B with B the displacement bound: below the skin the exact test (a pass over all
    // particles) cannot ask for a rebuild, so it is skipped. The factor covers rounding (|Σ v dt|
    // can exceed Σ |v| dt by an ulp). Mesh walls do not enter: their candidate rows are checked
    // particle by particle in the body frame (refresh below).
    const double B = s.displacement_bound * (1.0 + 1e-9);
    const bool may_need = 2.0 * B > s.skin;
    if (slots_changed) follow_slots(s);
    if (may_need && s.neighbours->needs_rebuild(s.store)) {
        // A few particles past their allowance renew their pairs alone (the list stays what a
        // build at the reference positions gives); otherwise, or when a sort is due, a build.
        neighbour::NeighbourList old_list = s.list;
        // A due locality check is made on the current list; a sort needs a full build.
        std::vector<std::uint32_t> order;
        const bool sort_due = sort_now(s, s.list, s.neighbours->ids_at_build(), order);
        if (!sort_due && s.neighbours->renew_movers(s.store, s.list))
            s.dynamics->after_rebuild(s, old_list, s.store.id, nullptr);
        else
            rebuild(s, true, &order);
    }
    if (s.meshes.size() > 0) s.meshes.refresh(s.store, s.skin, s.threads);
    s.timing.neighbour += clock.lap();

    s.sampling = s.want_energy;  // sampling steps also feed the wall stress bins
    const double walls_before = s.timing.walls;  // the force stage adds its mesh-contact time to walls
    s.last_stats = s.dynamics->forces(s, s.want_energy, s.last_wall_stats, /*forces_cleared=*/true);
    s.timing.pair_forces += clock.lap() - (s.timing.walls - walls_before);
    s.want_energy = false;
    s.record_contacts = false;
    s.sampling = false;

    // The closing half kick waits for the next step's opening kick (see SimState).
    s.closing_kick_pending = true;

    if (s.last_stats.max_overlap_ratio > 0.5 || s.step % 100 == 0) check_health();
}

void Simulation::advance(std::uint64_t n) {
    for (std::uint64_t k = 0; k < n; ++k) step();
}

void Simulation::check_health(double max_overlap_ratio) const {
    const Impl& s = *impl_;
    const std::size_t n = s.store.size();
    for (std::size_t i = 0; i < n; ++i) {
        if (is_finite(s.store.position[i]) && is_finite(s.store.velocity[i]) && is_finite(s.store.angular_velocity[i]))
            continue;
        std::ostringstream m;
        m << "particle id " << s.store.id[i] << " has a non-finite position or velocity at step " << s.step
          << " (t = " << s.time << " s). Likely cause: the time step " << s.dt
          << " s is too large for the contact stiffness (stability limit " << s.scales.stability_limit
          << " s), or an impossible configuration (particle squeezed through a wall).";
        throw SimulationError(m.str());
    }
    if (s.last_stats.max_overlap_ratio > max_overlap_ratio) {
        // Find the worst contact to name its particles (one O(pairs) pass, only on failure).
        double worst = 0.0;
        std::string who;
        for (std::size_t i = 0; i + 1 < s.list.offset.size(); ++i)
            for (std::uint32_t k = s.list.offset[i]; k < s.list.offset[i + 1]; ++k) {
                const std::uint32_t j = s.list.partner[k];
                const double d = norm(s.box.minimum_image(s.store.position[i], s.store.position[j]));
                const double r = (s.store.radius[i] + s.store.radius[j] - d) / std::min(s.store.radius[i], s.store.radius[j]);
                if (r > worst) {
                    worst = r;
                    who = "particles id " + std::to_string(s.store.id[i]) + " and " + std::to_string(s.store.id[j]);
                }
            }
        for (std::size_t i = 0; i < s.store.size(); ++i)
            for (int a = 0; a < 3; ++a) {
                if (s.box.boundary[a] != domain::Boundary::walls) continue;
                const double gap = std::min(s.store.position[i][a] - s.box.lo[a], s.box.hi[a] - s.store.position[i][a]);
                const double r = (s.store.radius[i] - gap) / s.store.radius[i];
                if (r > worst) {
                    worst = r;
                    who = "particle id " + std::to_string(s.store.id[i]) + " and a box wall";
                }
            }
        if (worst + 1e-12 < s.last_stats.max_overlap_ratio) who = "a particle and a mesh wall";
        std::ostringstream m;
        m << "runaway overlap: " << who << " reached overlap/radius = " << s.last_stats.max_overlap_ratio
          << " at step " << s.step << " (t = " << s.time << " s). Likely cause: dt " << s.dt
          << " s too large (limit " << s.scales.stability_limit
          << " s), a material too soft for the loads (raise youngs_modulus), or a particle pinched in a gap "
             "narrower than its diameter";
        throw SimulationError(m.str());
    }
}

double Simulation::time() const { return impl_->time; }
std::uint64_t Simulation::step_count() const { return impl_->step; }
double Simulation::dt() const { return impl_->dt; }
double Simulation::skin() const { return impl_->skin; }
double Simulation::mean_radius() const { return impl_->setup_mean_radius; }
const TimeScales& Simulation::time_scales() const { return impl_->scales; }
const contact::Effects& Simulation::effects() const { return impl_->effects; }
std::string Simulation::law_description() const { return impl_->dynamics->describe(); }
const scene::Scene& Simulation::scene() const { return impl_->scene; }
const particles::ParticleStore& Simulation::particles() const {
    to_full_step(*impl_, true);
    return impl_->store;
}
std::size_t Simulation::particle_count() const { return impl_->store.size(); }
particles::ParticleStore& Simulation::mutable_particles() {
    settle_at_full_step(*impl_);
    return impl_->store;
}
void Simulation::invalidate_neighbours() {
    rebuild(*impl_, false);
    // Particles changed by hand may have new radii: every mesh candidate row is rebuilt.
    impl_->meshes.rebuild(impl_->store, impl_->skin, impl_->step);
    impl_->last_stats = evaluate_at_rest(*impl_);
}
const Remover& Simulation::remover() const { return impl_->remover; }
std::vector<RemovedParticle> Simulation::take_removed() { return impl_->remover.take_new_records(); }
std::size_t Simulation::rebuild_count() const { return impl_->neighbours->build_count(); }
std::uint64_t Simulation::sort_count() const { return impl_->sort_count; }
std::uint64_t Simulation::inserted_count() const { return impl_->inserted; }
const std::vector<FillSummary>& Simulation::fill_summaries() const { return impl_->fill_summaries; }
std::size_t Simulation::mesh_count() const { return impl_->meshes.size(); }
std::string Simulation::mesh_name(std::size_t k) const { return impl_->meshes[k].wall.name(); }
std::pair<Vec3, Vec3> Simulation::mesh_load(std::size_t k) const {
    auto& w = const_cast<walls::MeshWall&>(impl_->meshes[k].wall);
    return {w.loads().force, w.loads().torque};
}
WallStressProfile Simulation::mesh_stress(std::size_t k) const {
    WallStressProfile p;
    const auto& st = impl_->meshes[k];
    if (!st.stress) return p;
    const auto& spec = impl_->scene.meshes[k];
    p.axial_bins = spec.stress_axial_bins;
    p.angular_bins = spec.stress_angular_bins;
    p.axial_min = spec.stress_axial_min;
    p.axial_max = spec.stress_axial_max;
    p.samples = st.stress->samples();
    for (std::size_t b = 0; b < st.stress->size(); ++b) {
        p.area.push_back(st.stress->area(b));
        p.normal_stress.push_back(st.stress->normal_stress(b));
        p.shear_stress.push_back(st.stress->shear_stress(b));
    }
    return p;
}
TriangleMesh Simulation::mesh_in_world(std::size_t k) const {
    const auto& w = impl_->meshes[k].wall;
    TriangleMesh m;
    m.name = w.name();
    m.vertices.reserve(w.vertices().size());
    for (const auto& v : w.vertices()) m.vertices.push_back(w.pose().to_world(v));
    m.triangles = w.triangles();
    return m;
}
void Simulation::request_energy() { impl_->want_energy = true; }
void Simulation::request_contacts() {
    impl_->want_energy = true;
    impl_->record_contacts = true;
}
const std::vector<contact::RecordedContact>& Simulation::recorded_contacts() const { return impl_->recorded; }
double Simulation::mesh_angle(std::size_t k) const { return impl_->meshes[k].wall.angle(); }
Vec3 Simulation::mesh_axis(std::size_t k) const { return impl_->meshes[k].wall.axis_direction(); }

std::size_t Simulation::memory_bytes() const {
    const Impl& s = *impl_;
    const std::size_t per_particle = 5 * sizeof(Vec3) + 5 * sizeof(double) + sizeof(std::uint32_t) + sizeof(std::uint64_t);
    return per_particle * s.store.position.capacity() +
           sizeof(std::uint32_t) * (s.list.offset.capacity() + s.list.partner.capacity()) + s.dynamics->memory_bytes();
}

const StageTimes& Simulation::stage_times() const { return impl_->timing; }

Diagnostics Simulation::diagnostics() const {
    to_full_step(*impl_, true);
    const Impl& s = *impl_;
    Diagnostics d;
    for (std::size_t i = 0; i < s.store.size(); ++i) {
        const double m = s.store.mass[i];
        const Vec3& v = s.store.velocity[i];
        const Vec3& w = s.store.angular_velocity[i];
        d.kinetic_energy += 0.5 * m * norm2(v);
        d.rotational_energy += 0.5 * s.store.inertia[i] * norm2(w);
        d.momentum += v * m;
        d.angular_momentum += cross(s.store.position[i], v * m) + w * s.store.inertia[i];
    }
    d.elastic_energy = s.last_stats.elastic_energy;
    d.contacts = s.last_stats.contacts;
    d.wall_contacts = s.last_wall_stats.contacts;
    d.box_wall_force = s.last_wall_stats.wall_force;
    d.max_overlap_ratio = s.last_stats.max_overlap_ratio;
    return d;
}

std::string Simulation::case_hash() const {
    const Impl& s = *impl_;
    std::ostringstream h;
    h.precision(17);
    for (const auto& m : s.scene.materials) h << m.name << m.youngs_modulus << ' ' << m.poisson_ratio << ' ' << m.density << ';';
    for (const auto& i : s.scene.interactions)
        h << i.a << i.b << i.restitution << ' ' << i.friction << ' ' << i.rolling_friction << ' ' << i.rolling_damping << ' '
          << i.cohesion_energy_density << ' ' << i.surface_energy << ' ' << i.normal_stiffness << ';';
    h << static_cast<int>(s.scene.contact.normal) << static_cast<int>(s.scene.contact.tangential_spring)
      << static_cast<int>(s.scene.contact.lever_arm) << s.scene.contact.clamp_normal_force
      << static_cast<int>(s.scene.contact.rolling) << static_cast<int>(s.scene.contact.cohesion) << ';';
    for (int a = 0; a < 3; ++a) h << s.box.lo[a] << ' ' << s.box.hi[a] << ' ' << static_cast<int>(s.box.boundary[a]) << ';';
    h << s.scene.gravity.x << ' ' << s.scene.gravity.y << ' ' << s.scene.gravity.z << ';' << s.dt << ';';
    const std::string text = h.str();
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx",
                  static_cast<unsigned long long>(io::fnv1a64(text.data(), text.size())));
    return buf;
}

io::Checkpoint Simulation::checkpoint() {
    // The integration state exactly as the next step will find it, changing nothing: velocities at
    // the half step while the closing kick is pending (leapfrog form, SimState), this step's forces,
    // and the neighbour list's build (positions, count, pose of the walls, displacement bound), so
    // that the restart rebuilds the same lists and the run goes on as if never interrupted.
    Impl& s = *impl_;
    io::Checkpoint c;
    c.time = s.time;
    c.step = s.step;
    c.next_id = s.next_id;
    c.particles = s.store;
    if (s.observed_at_full_step) {
        c.particles.velocity = s.half_step_velocity;
        c.particles.angular_velocity = s.half_step_angular_velocity;
    }
    c.accumulators["integrator.closing_kick_pending"] = s.closing_kick_pending ? 1.0 : 0.0;
    c.accumulators["neighbour.build_count"] = static_cast<double>(s.neighbours->build_count());
    c.accumulators["neighbour.sort_count"] = static_cast<double>(s.sort_count);
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
        // The body-frame centres the mesh candidate rows were built at: restore() rebuilds the
        // very rows (and allowances) from them.
        auto& ref = c.arrays["mesh." + std::to_string(k) + ".candidate_reference"];
        const auto& r = s.meshes[k].candidates.reference;
        ref.reserve(3 * r.size());
        for (const Vec3& x : r) ref.insert(ref.end(), {x.x, x.y, x.z});
    }
    c.accumulators["neighbour.displacement_bound"] = s.displacement_bound;
    const auto& x0 = s.neighbours->positions_at_build();
    auto& flat = c.arrays["neighbour.positions_at_build"];
    flat.reserve(3 * x0.size());
    for (const Vec3& x : x0) flat.insert(flat.end(), {x.x, x.y, x.z});
    c.arrays["neighbour.allowance_at_build"] = s.neighbours->allowances();
    c.accumulators["neighbour.reference_speed"] = s.neighbours->reference_speed();
    s.dynamics->export_history(s, c);
    c.mesh_history = export_mesh_history(s.meshes);
    c.rng_states["insertion"] = io::rng_state(s.rng);
    c.accumulators["inserted"] = static_cast<double>(s.inserted);
    c.accumulators["next_sort_step"] = static_cast<double>(s.next_sort_step);
    c.accumulators["setup.min_radius"] = s.setup_min_radius;
    c.accumulators["setup.max_radius"] = s.setup_max_radius;
    c.accumulators["setup.mean_radius"] = s.setup_mean_radius;
    for (const auto& f : s.fill_summaries) {
        const std::string p = "fill." + std::to_string(f.insertion) + ".";
        c.accumulators[p + "particles"] = static_cast<double>(f.particles);
        c.accumulators[p + "volume_fraction"] = f.volume_fraction;
        c.accumulators[p + "max_overlap_ratio"] = f.max_overlap_ratio;
        c.accumulators[p + "free_volume"] = f.free_volume;
    }
    c.accumulators["removed"] = static_cast<double>(s.remover.removed_count());
    c.accumulators["lost"] = static_cast<double>(s.remover.lost_count());
    auto& rm = const_cast<Remover&>(s.remover).removed_mass_ref();
    for (std::size_t k = 0; k < rm.size(); ++k) c.accumulators["removed_mass." + std::to_string(k)] = rm[k];
    for (std::size_t k = 0; k < s.rate_inserters.size(); ++k) {
        auto& r = s.rate_inserters[k];
        const std::string p = "rate_insertion." + std::to_string(k) + ".";
        c.accumulators[p + "last_time"] = r.last_time();
        c.accumulators[p + "inserted_mass"] = r.inserted_mass_ref();
        c.accumulators[p + "owed_mass"] = r.owed_mass_ref();
        c.accumulators[p + "pending_radius"] = r.pending_radius();
        if (r.level_controlled() && std::isfinite(r.level_ref())) c.accumulators[p + "level"] = r.level_ref();
    }
    // Wall stress bins are averages over the whole run: their sums go into the checkpoint so that
    // a restarted run's averages still cover the time before the restart.
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
        const auto& bins = s.meshes[k].stress;
        if (!bins) continue;
        const std::string p = "mesh_stress." + std::to_string(k) + ".";
        c.accumulators[p + "samples"] = static_cast<double>(bins->samples());
        c.accumulators[p + "bins"] = static_cast<double>(bins->size());
        for (std::size_t b = 0; b < bins->size(); ++b) {
            c.accumulators[p + "normal." + std::to_string(b)] = bins->normal_sums()[b];
            c.accumulators[p + "shear." + std::to_string(b)] = bins->shear_sums()[b];
        }
    }
    c.case_hash = case_hash();
    return c;
}

void Simulation::restore(const io::Checkpoint& c) { restore_from(c, particles::ParticleStore(c.particles)); }

void Simulation::restore(io::Checkpoint&& c) {
    particles::ParticleStore p = std::move(c.particles);
    restore_from(c, std::move(p));
}

void Simulation::restore_from(const io::Checkpoint& c, particles::ParticleStore&& particles) {
    Impl& s = *impl_;
    s.closing_kick_pending = false;
    s.observed_at_full_step = false;
    if (c.case_hash != case_hash())
        throw InputError({s.scene.source_file}, "--restart",
                         "the checkpoint was written by a case with different physics (case hash " + c.case_hash +
                             ", this case " + case_hash() + ")",
                         "restart with the same case file and --set overrides as the original run (only time.end_time "
                         "and [output] may change)");
    auto acc = [&](const std::string& k) {
        auto it = c.accumulators.find(k);
        return it == c.accumulators.end() ? 0.0 : it->second;
    };
    s.time = c.time;
    s.step = c.step;
    s.next_id = c.next_id;
    s.store = std::move(particles);
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
        auto& bins = s.meshes[k].stress;
        if (!bins) continue;
        const std::string p = "mesh_stress." + std::to_string(k) + ".";
        if (!c.accumulators.count(p + "samples")) {
            std::cerr << "warning: the checkpoint has no wall stress sums for mesh " << k
                      << " (written without stress bins, or by an older screwdem): its stress averages "
                         "cover only the time after the restart, t >= " << c.time << " s\n";
            continue;
        }
        std::vector<double> normal(bins->size()), shear(bins->size());
        for (std::size_t b = 0; b < bins->size(); ++b) {
            normal[b] = acc(p + "normal." + std::to_string(b));
            shear[b] = acc(p + "shear." + std::to_string(b));
        }
        if (static_cast<std::size_t>(acc(p + "bins")) != bins->size() ||
            !bins->restore_sums(static_cast<std::uint64_t>(acc(p + "samples")), normal, shear))
            std::cerr << "warning: the stress binning of mesh " << k << " changed since the checkpoint ("
                      << acc(p + "bins") << " bins, now " << bins->size()
                      << "): its stress averages cover only the time after the restart, t >= " << c.time << " s\n";
    }
    if (auto it = c.rng_states.find("insertion"); it != c.rng_states.end()) io::restore_rng(s.rng, it->second);
    s.inserted = static_cast<std::uint64_t>(acc("inserted"));
    s.fill_summaries.clear();
    for (std::size_t k = 0; k < s.scene.insertions.size(); ++k) {
        const std::string p = "fill." + std::to_string(k) + ".";
        if (!c.accumulators.count(p + "volume_fraction")) continue;
        s.fill_summaries.push_back({k, static_cast<std::uint64_t>(acc(p + "particles")), acc(p + "volume_fraction"),
                                    acc(p + "max_overlap_ratio"), acc(p + "free_volume")});
    }
    s.next_sort_step = static_cast<std::uint64_t>(acc("next_sort_step"));
    s.sort_count = static_cast<std::uint64_t>(acc("neighbour.sort_count"));
    s.remover.removed_ref() = static_cast<std::uint64_t>(acc("removed"));
    s.remover.lost_ref() = static_cast<std::uint64_t>(acc("lost"));
    auto& rm = s.remover.removed_mass_ref();
    rm.assign(s.scene.outlets.size(), 0.0);
    for (std::size_t k = 0; k < rm.size(); ++k) rm[k] = acc("removed_mass." + std::to_string(k));
    for (std::size_t k = 0; k < s.rate_inserters.size(); ++k) {
        auto& r = s.rate_inserters[k];
        const std::string p = "rate_insertion." + std::to_string(k) + ".";
        r.last_time() = acc(p + "last_time");
        r.inserted_mass_ref() = acc(p + "inserted_mass");
        r.owed_mass_ref() = acc(p + "owed_mass");
        r.pending_radius() = acc(p + "pending_radius");
        if (c.accumulators.count(p + "level")) r.level_ref() = acc(p + "level");
    }
    s.list = {};
    s.last_stats = {};
    s.closing_kick_pending = acc("integrator.closing_kick_pending") != 0.0;
    const auto x0 = c.arrays.find("neighbour.positions_at_build");
    if (x0 == c.arrays.end() || x0->second.size() != 3 * s.store.size()) {
        // Older checkpoints were written right after a rebuild at the full step: build here.
        s.neighbours->build(s.store, s.list);
        s.displacement_bound = 0.0;
        if (s.meshes.size() > 0) {
            s.meshes.move_to(s.time);
            s.meshes.rebuild(s.store, s.skin, s.step);
        }
        import_mesh_history(s.meshes, c.mesh_history, s.scene.source_file);
        s.dynamics->import_history(s, c);
        return;
    }
    // The last build again, from its positions and at its wall pose: the same pair list, wall
    // candidates and displacement reference as the interrupted run had.
    std::vector<Vec3> now(s.store.size());
    for (std::size_t i = 0; i < now.size(); ++i) {
        now[i] = s.store.position[i];
        s.store.position[i] = {x0->second[3 * i], x0->second[3 * i + 1], x0->second[3 * i + 2]};
    }
    const auto a0 = c.arrays.find("neighbour.allowance_at_build");
    const bool has_allowance = a0 != c.arrays.end() && a0->second.size() == s.store.size();
    s.neighbours->build(s.store, s.list, has_allowance ? std::span<const double>(a0->second) : std::span<const double>());
    s.neighbours->continue_build_count(static_cast<std::size_t>(acc("neighbour.build_count")));
    s.neighbours->continue_reference_speed(acc("neighbour.reference_speed"));
    s.displacement_bound = acc("neighbour.displacement_bound");
    s.dynamics->import_history(s, c);  // box-wall candidates from the build positions too
    s.store.position.swap(now);
    if (s.meshes.size() > 0) {
        s.meshes.move_to(s.time);
        std::vector<std::vector<Vec3>> refs(s.meshes.size());
        bool saved = true;
        for (std::size_t k = 0; k < s.meshes.size() && saved; ++k) {
            const auto it = c.arrays.find("mesh." + std::to_string(k) + ".candidate_reference");
            saved = it != c.arrays.end() && it->second.size() == 3 * s.store.size();
            if (!saved) break;
            refs[k].resize(s.store.size());
            for (std::size_t i = 0; i < refs[k].size(); ++i)
                refs[k][i] = {it->second[3 * i], it->second[3 * i + 1], it->second[3 * i + 2]};
        }
        // Without the rows' centres (an older checkpoint) the rows are built here: exact, though
        // not the rows the interrupted run had.
        if (saved) s.meshes.restore(refs, s.store.radius, s.skin);
        else s.meshes.rebuild(s.store, s.skin, s.step);
    }
    import_mesh_history(s.meshes, c.mesh_history, s.scene.source_file);
}

}  // namespace screwdem::sim
