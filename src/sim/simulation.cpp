#include "screwdem/sim/simulation.hpp"

#include <algorithm>
#include <cmath>
#include <sstream>

#include "contact_inputs.hpp"
#include "dynamics.hpp"
#include "neighbour_upkeep.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/integrate/velocity_verlet.hpp"
#include "setup_stages.hpp"
#include "sim_state.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::sim {

Simulation::Simulation(const scene::Scene& scene, int threads) : impl_(std::make_unique<Impl>()) {
    setup(scene, threads, nullptr);
}

Simulation::Simulation(const scene::Scene& scene, int threads, const io::Checkpoint& restart)
    : impl_(std::make_unique<Impl>()) {
    // A checkpoint without the set-up radii (older files) falls back to reading the imports.
    setup(scene, threads, recorded_setup_radii(restart) ? &restart : nullptr);
}

void Simulation::setup(const scene::Scene& scene, int threads, const io::Checkpoint* restart) {
#ifdef SCREWDEM_HAVE_OPENMP
    if (threads > 0) omp_set_num_threads(threads);  // the fills run with it too
#endif
    Impl& s = *impl_;
    scene_stage(s, scene);
    // The stages of setup_stages.hpp, in order. A restart takes its particles from the
    // checkpoint (restore() next) and the radii from its record: no imports, no fills.
    const std::optional<SetupRadii> recorded = restart ? recorded_setup_radii(*restart) : std::nullopt;
    if (!restart) import_stage(s);
    radii_stage(s, recorded ? &*recorded : nullptr);
    s.scales = time_step_stage(scene, s.table, s.setup_min_radius,
                               s.has_box_walls ? static_cast<std::int64_t>(s.wall_material) : -1);
    s.params = law_params_of(scene.contact, s.dt());
    walls_stage(s, restart != nullptr);
    insertion_stage(s, restart != nullptr);
    threads_stage(s, threads, restart ? restart->particles.size() : s.store.size());
    first_build_stage(s, scene.output.snapshot_contacts && restart == nullptr);
}

Simulation::~Simulation() = default;

SimState& Simulation::state() { return *impl_; }

namespace {

/// Applies a pending closing half kick. `keep_half_step`: save the half-step v and ω first, so that
/// step() can put them back and the trajectory stays the one nobody looked at.
void to_full_step(SimState& s, bool keep_half_step) {
    if (!s.closing_kick_pending || s.observed_at_full_step) return;
    if (keep_half_step) {
        s.half_step_velocity.assign(s.store.velocity.begin(), s.store.velocity.end());
        s.half_step_angular_velocity.assign(s.store.angular_velocity.begin(), s.store.angular_velocity.end());
    }
    integrate::kick(s.store, 0.5 * s.dt(), s.scene.gravity, s.effects.gravity, s.dynamics->exerts_torque());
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
    const double half = 0.5 * s.dt();
    const bool rotation = s.dynamics->exerts_torque();
    if (s.observed_at_full_step) {  // put back the half-step velocities nobody changed
        std::copy(s.half_step_velocity.begin(), s.half_step_velocity.end(), s.store.velocity.begin());
        std::copy(s.half_step_angular_velocity.begin(), s.half_step_angular_velocity.end(),
                  s.store.angular_velocity.begin());
        s.observed_at_full_step = false;
    }
    // Opening half kick, plus last step's closing half kick when it is pending (one kick of dt).
    // The forces are used for the last time here: the same pass zeroes them for this step's sum.
    const double first_kick = s.closing_kick_pending ? s.dt() : half;
    s.closing_kick_pending = false;
    // Stage timers (StageTimes): clock reads only, the trajectory does not depend on them.
    StageClock clock;
    s.displacement_bound += s.dt() * integrate::kick_drift(s.store, first_kick, s.dt(), s.scene.gravity,
                                                           s.effects.gravity, rotation, /*clear_forces=*/true);
    s.time = static_cast<double>(s.step + 1) * s.dt();  // no accumulated round-off in t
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
            const auto k = ins.step(s.store, s.time, s.box, mesh_clearance(s), s.next_id, s.rng);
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
        else rebuild(s, true, &order);
    }
    if (s.meshes.size() > 0) s.meshes.refresh(s.store, s.skin, s.threads);
    s.timing.neighbour += clock.lap();

    s.sampling = s.want_energy;                  // sampling steps also feed the wall stress bins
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
          << " (t = " << s.time << " s). Likely cause: the time step " << s.dt()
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
                const double r = (s.store.radius[i] + s.store.radius[j] - d) /
                                 std::min(s.store.radius[i], s.store.radius[j]);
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
        m << "runaway overlap: " << who << " reached overlap/radius = " << s.last_stats.max_overlap_ratio << " at step "
          << s.step << " (t = " << s.time << " s). Likely cause: dt " << s.dt() << " s too large (limit "
          << s.scales.stability_limit
          << " s), a material too soft for the loads (raise youngs_modulus), or a particle pinched in a gap "
             "narrower than its diameter";
        throw SimulationError(m.str());
    }
}

double Simulation::time() const { return impl_->time; }
std::uint64_t Simulation::step_count() const { return impl_->step; }
double Simulation::dt() const { return impl_->dt(); }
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
    const auto& w = impl_->meshes[k].wall;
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

namespace {

/// Heap bytes of the particle arrays as allocated (each array's capacity).
std::size_t store_bytes(const particles::ParticleStore& p) {
    const auto bytes = [](const auto& v) { return sizeof(v[0]) * v.capacity(); };
    return bytes(p.position) + bytes(p.velocity) + bytes(p.angular_velocity) + bytes(p.force) + bytes(p.torque) +
           bytes(p.radius) + bytes(p.mass) + bytes(p.inverse_mass) + bytes(p.inertia) + bytes(p.inverse_inertia) +
           bytes(p.material) + bytes(p.id);
}

}  // namespace

std::size_t Simulation::memory_bytes() const {
    const Impl& s = *impl_;
    return store_bytes(s.store) + sizeof(std::uint32_t) * (s.list.offset.capacity() + s.list.partner.capacity()) +
           s.dynamics->memory_bytes();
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

}  // namespace screwdem::sim
