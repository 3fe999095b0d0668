#include "screwdem/sim/wall_time_estimate.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <iomanip>
#include <sstream>
#include <stdexcept>
#include <system_error>
#include <time.h>
#include <unistd.h>

#include "screwdem/core/constants.hpp"
#include "screwdem/scene/size_moments.hpp"
#include "screwdem/sim/simulation.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::sim {

namespace fs = std::filesystem;

namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

/// CPU time of the process, all threads [s]: unlike wall time it does not depend on how many other
/// jobs share the machine.
double cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

int threads_in_use() {
#ifdef SCREWDEM_HAVE_OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

/// Timed stepping of a simulation in chunks of doubling length (up to 256 steps). Stops at
/// `max_steps`, or after `max_budget` CPU seconds, or once the simulated time has reached
/// `until` and at least `min_budget` CPU seconds and `min_steps` steps are done. The first step
/// (neighbour build) is not timed. The last third of the wall time is kept apart as the "late"
/// window: the most developed state the trial saw.
struct TrialResult {
    std::uint64_t steps = 0;
    double seconds = 0.0;       ///< CPU seconds of the timed steps
    double wall_seconds = 0.0;  ///< wall seconds of the timed steps
    double mean_particles = 0.0;
    double mean_contacts = 0.0;
    std::uint64_t late_steps = 0;
    double late_seconds = 0.0;
    double late_particles = 0.0;
    double late_contacts = 0.0;
    double end_time = 0.0;  ///< simulated time at the end of the trial [s]
    double end_particles = 0.0;
    double removal_rate = 0.0;    ///< particles leaving per simulated second over the discharge window [1/s]
    double removal_window = 0.0;  ///< length of that window [s]
};

/// `discharge_window`: the removal rate is measured over at least this much simulated time at the
/// end of the trial (a revolution of the screw: its discharge is periodic), and over the late window.
TrialResult timed_trial(Simulation& sim, double min_budget, double max_budget, double until, std::uint64_t min_steps,
                        std::uint64_t max_steps, double discharge_window = 0.0) {
    sim.step();
    struct Chunk {
        std::uint64_t n;
        double seconds, particles, contacts;
        double end_time, removed;  // at the end of the chunk
    };
    std::vector<Chunk> chunks;
    TrialResult r;
    std::uint64_t chunk = 1;
    while (r.steps < max_steps && r.seconds < max_budget &&
           (r.seconds < min_budget || r.steps < min_steps || sim.time() < until)) {
        const std::uint64_t n = std::min(chunk, max_steps - r.steps);
        const auto t0 = Clock::now();
        const double c0 = cpu_seconds();
        sim.advance(n);
        const double sec = cpu_seconds() - c0;
        r.wall_seconds += seconds_since(t0);
        const Diagnostics d = sim.diagnostics();
        // The state at the end of a chunk stands for the whole chunk.
        chunks.push_back({n, sec, static_cast<double>(sim.particle_count()), static_cast<double>(d.contacts),
                          sim.time(), static_cast<double>(sim.remover().removed_count())});
        r.seconds += sec;
        r.steps += n;
        chunk = std::min<std::uint64_t>(chunk * 2, 256);
    }
    double n_sum = 0, c_sum = 0;
    for (const auto& c : chunks) {
        n_sum += static_cast<double>(c.n) * c.particles;
        c_sum += static_cast<double>(c.n) * c.contacts;
    }
    const double steps = static_cast<double>(std::max<std::uint64_t>(1, r.steps));
    r.mean_particles = n_sum / steps;
    r.mean_contacts = c_sum / steps;
    double ln = 0, lc = 0;
    auto it = chunks.rbegin();
    for (; it != chunks.rend() && (r.late_seconds < r.seconds / 3 || r.late_steps < 20); ++it) {
        r.late_steps += it->n;
        r.late_seconds += it->seconds;
        ln += static_cast<double>(it->n) * it->particles;
        lc += static_cast<double>(it->n) * it->contacts;
    }
    // Removal (outlets, lost particles) over the late window, widened to the discharge window.
    if (!chunks.empty()) {
        const Chunk& last = chunks.back();
        const Chunk* first = it != chunks.rend() ? &*it : nullptr;  // the chunk before the window
        while (first && last.end_time - first->end_time < discharge_window) {
            ++it;
            first = it != chunks.rend() ? &*it : nullptr;
        }
        const double t_from = first ? first->end_time : 0.0;
        const double removed_from = first ? first->removed : 0.0;
        r.removal_window = last.end_time - t_from;
        if (r.removal_window > 0) r.removal_rate = (last.removed - removed_from) / r.removal_window;
    }
    const double late = static_cast<double>(std::max<std::uint64_t>(1, r.late_steps));
    r.late_particles = ln / late;
    r.late_contacts = lc / late;
    r.end_time = sim.time();
    r.end_particles = static_cast<double>(sim.particle_count());
    return r;
}

/// The material (name) and radius of the case's particles for the lattice micro-run.
std::pair<std::string, double> lattice_particle(const scene::Scene& sc, const Simulation& sim) {
    std::string material;
    for (const auto& ins : sc.insertions)
        if (material.empty()) material = ins.material;
    for (const auto& imp : sc.imports)
        if (material.empty()) material = imp.material;
    double radius = 0.0;
    const auto& p = sim.particles();
    if (p.size() > 0) {
        for (double r : p.radius) radius += r;
        radius /= static_cast<double>(p.size());
    } else if (!sc.insertions.empty()) {
        radius = std::cbrt(3.0 * scene::mean_particle_volume(sc.insertions.front().size) / (4.0 * pi));
    }
    return {material, radius};
}

/// Seconds per step of a static simple-cubic lattice of n³ spheres in a periodic cube, spacing s.
/// Returns (seconds per step, contacts).
std::pair<double, double> lattice_cost(const scene::Scene& sc, const std::string& material, double radius,
                                       double spacing, int threads, double budget, const fs::path& dir) {
    const int n = 8;
    const double L = n * spacing;
    const fs::path csv = dir / ("lattice_" + std::to_string(static_cast<long long>(spacing * 1e12)) + ".csv");
    {
        std::ofstream f(csv);
        f << "x,y,z,radius,vx,vy,vz\n" << std::setprecision(17);
        for (int i = 0; i < n; ++i)
            for (int j = 0; j < n; ++j)
                for (int k = 0; k < n; ++k)
                    f << (i + 0.5) * spacing << "," << (j + 0.5) * spacing << "," << (k + 0.5) * spacing << ","
                      << radius << ",0,0,0\n";
    }
    scene::Scene lat = sc;
    lat.box.lo = {0, 0, 0};
    lat.box.hi = {L, L, L};
    lat.box.boundary = {domain::Boundary::periodic, domain::Boundary::periodic, domain::Boundary::periodic};
    lat.gravity = {0, 0, 0};
    lat.insertions.clear();
    lat.outlets.clear();
    lat.meshes.clear();
    lat.coarse_graining.clear();
    lat.imports.clear();
    scene::ImportSpec imp;
    imp.file = csv.string();
    imp.format = "csv";
    imp.material = material;
    lat.imports.push_back(imp);
    Simulation sim(lat, threads);
    const TrialResult r = timed_trial(sim, budget, budget, 0.0, 20, 1u << 20);
    return {r.seconds / static_cast<double>(r.steps), r.mean_contacts};
}

/// Largest extent of the particles along the gravity direction [m] (0 when none).
double extent_along(const particles::ParticleStore& p, const Vec3& g_dir) {
    if (p.size() == 0) return 0.0;
    double lo = 1e300, hi = -1e300;
    for (const auto& x : p.position) {
        const double h = -(x.x * g_dir.x + x.y * g_dir.y + x.z * g_dir.z);
        lo = std::min(lo, h);
        hi = std::max(hi, h);
    }
    return hi - lo;
}

}  // namespace

double ParticleCountModel::count_at(double t) const {
    double n = initial;
    for (const auto& r : ramps) n += r.rate * std::clamp(t - r.start, 0.0, std::max(0.0, r.end - r.start));
    return n;
}

double ParticleCountModel::integral(double T) const {
    double s = initial * T;
    for (const auto& r : ramps) {
        // ∫_0^T r·clamp(t − s, 0, e − s) dt: a ramp from s to min(e, T), then constant.
        const double a = std::min(r.start, T), b = std::clamp(r.end, a, T);
        s += r.rate * (0.5 * (b - a) * (b - a) + (b - a) * (T - b));
    }
    return s;
}

double ParticleCountModel::particle_steps(double dt, double T) const {
    // Σ_{k=1}^{n} N(k dt): the trapezoid rule of ∫_0^{n dt} N is exact for piecewise-linear N whose
    // kinks lie on steps, and Σ_{k=1}^{n} = trapezoid/dt + (N(n dt) − N(0))/2.
    const double n = std::round(T / dt);
    const double end = n * dt;
    return integral(end) / dt + 0.5 * (count_at(end) - count_at(0.0));
}

ParticleCountModel particle_count_model(const scene::Scene& sc, double particles_at_start) {
    ParticleCountModel m;
    m.initial = particles_at_start;
    for (const auto& ins : sc.insertions) {
        if (ins.kind != scene::InsertionSpec::Kind::rate) continue;
        double rho = 0.0;
        for (const auto& mat : sc.materials)
            if (mat.name == ins.material) rho = mat.density;
        const double mass = rho * scene::mean_particle_volume(ins.size);
        if (mass <= 0) continue;
        m.ramps.push_back({ins.start_time, ins.end_time, ins.mass_rate / mass});
    }
    return m;
}

WallTimeEstimate estimate_wall_time(const scene::Scene& sc, const EstimateOptions& opt) {
    Simulation sim(sc, opt.threads);
    return estimate_wall_time(sim, sc, opt);
}

namespace {

/// When a case has developed enough for the trial's late window to stand for the rest of it.
struct Development {
    double g = 0.0;        ///< |gravity| [m/s^2]
    double settle = 0.0;   ///< fall time of the particles' extent (or the box's) under gravity [s]
    double develop = 0.0;  ///< simulated time the trial runs to (within its CPU budget) [s]
    double period = 0.0;   ///< longest revolution of a rotating mesh (0: none) [s]
};

/// Time for the case to develop: the fall of its particles (gravity) and half a turn of a
/// rotating mesh. The trial runs the case itself up to there (within its CPU budget).
Development development_of(const Simulation& sim, const scene::Scene& sc) {
    Development d;
    d.g = std::sqrt(sc.gravity.x * sc.gravity.x + sc.gravity.y * sc.gravity.y + sc.gravity.z * sc.gravity.z);
    if (d.g > 0) {
        const Vec3 gd = sc.gravity * (1.0 / d.g);
        double h = extent_along(sim.particles(), gd);
        if (h <= 0)
            h = std::fabs(sc.box.hi.x - sc.box.lo.x) * std::fabs(gd.x) +
                std::fabs(sc.box.hi.y - sc.box.lo.y) * std::fabs(gd.y) +
                std::fabs(sc.box.hi.z - sc.box.lo.z) * std::fabs(gd.z);
        d.settle = std::sqrt(2.0 * h / d.g);
    }
    // 1.5 × the fall time: the late window of the trial then sees the landed bed, not the landing
    // (whose fast particles rebuild the neighbour list every few steps).
    d.develop = 1.5 * d.settle;
    for (const auto& m : sc.meshes)
        if (m.motion == scene::MeshWallSpec::Motion::rotate && m.angular_velocity != 0)
            d.develop = std::max(d.develop, m.start_time + pi / std::fabs(m.angular_velocity));
    // A rate insertion changes the state once it starts: its particles fall onto the bed.
    for (const auto& ins : sc.insertions)
        if (ins.kind == scene::InsertionSpec::Kind::rate && ins.start_time < sc.time.end_time)
            d.develop = std::max(d.develop, ins.start_time + d.settle);
    // The case's own statement of when its flow is steady (output.startup_time, from which the
    // feed-rate statistics start): the trial's late window then sees the steady discharge.
    d.develop = std::max(d.develop, sc.output.startup_time);
    d.develop = std::min(d.develop, 0.5 * sc.time.end_time);
    // Discharge of a screw is periodic in its revolution: its rate is averaged over one at least.
    for (const auto& m : sc.meshes)
        if (m.motion == scene::MeshWallSpec::Motion::rotate && m.angular_velocity != 0)
            d.period = std::max(d.period, 2.0 * pi / std::fabs(m.angular_velocity));
    return d;
}

/// Lattice micro-run: the extra cost of a contact on this binary, with the case's law. Sets the
/// lattice's cost per particle-step and the cost per contact-step of `e` (0 when the case has no
/// particle to copy, or the micro-run failed: then a note says so).
void measure_contact_cost(const Simulation& sim, const scene::Scene& sc, const EstimateOptions& opt, WallTimeEstimate& e) {
    const auto [material, radius] = lattice_particle(sc, sim);
    double per_contact = 0.0, lattice_particle_cost = 0.0;
    if (!material.empty() && radius > 0) {
        const fs::path dir = fs::temp_directory_path() / ("screwdem_estimate_" + std::to_string(::getpid()));
        fs::create_directories(dir);
        try {
            const auto [t_free, c_free] = lattice_cost(sc, material, radius, 2.6 * radius, e.threads, opt.micro_seconds,
                                                       dir);
            const auto [t_dense, c_dense] = lattice_cost(sc, material, radius, 2.0 * radius * (1 - 1e-3), e.threads,
                                                         opt.micro_seconds, dir);
            lattice_particle_cost = t_free / 512.0;
            if (c_dense > c_free) per_contact = std::max(0.0, (t_dense - t_free) / (c_dense - c_free));
        } catch (const std::exception& ex) {
            // The estimate must never make `check` fail: without b, a absorbs the contacts.
            e.note += std::string("lattice micro-run failed (") + ex.what() + "), contact cost not separated; ";
            per_contact = 0.0;
        }
        std::error_code ec;
        fs::remove_all(dir, ec);
    }
    e.lattice_particle_step = lattice_particle_cost;
    e.cost.per_contact_step = per_contact;
}

/// The rest of the run, from the end of the trial: N(t) from the insertions, shifted by what
/// the trial saw leave (outlets, lost particles); contacts per particle as at the end of the
/// trial, rising to a settled bed's by the end of the fall when the trial stopped earlier. Sets
/// the particle-steps, contact-steps and remaining steps of `e`.
void extrapolate_rest(const TrialResult& trial, const Development& dev, const ParticleCountModel& model, bool friction,
                      double dt, WallTimeEstimate& e) {
    const double t_settle = dev.settle;
    const double c_late = trial.late_particles >= 1.0 ? trial.late_contacts / trial.late_particles : 0.0;
    double c_end = c_late;
    if (dev.g > 0 && trial.end_time < t_settle) {
        // A settled bed: coordination number Z ≈ 4.5–5 with friction, ≈ 6 without (random packings),
        // i.e. Z/2 pair contacts per particle, plus the wall contacts (2.47 in the settled
        // demo_settle bed, μ = 0.5).
        c_end = std::max(c_late, friction ? 2.5 : 3.0);
    }
    e.settled_contacts_per_particle = c_end;
    e.settle_time = t_settle;
    // Particles keep leaving at the rate the trial saw last (outlets of a developed feeder; a
    // draining hopper until it is empty).
    const double shift = trial.end_particles - model.count_at(trial.end_time);
    const double T = e.steps * dt, t0 = trial.end_time;
    const double remaining_steps = std::max(0.0, e.steps - static_cast<double>(trial.steps) - 1.0);
    const int parts = 2000;
    double ns = 0.0, cs = 0.0;
    for (int k = 0; k < parts; ++k) {
        const double t = t0 + (k + 0.5) * (T - t0) / parts;
        const double c = t < t_settle && t_settle > t0 ? c_late + (c_end - c_late) * (t - t0) / (t_settle - t0) : c_end;
        const double n = std::max(0.0, model.count_at(t) + shift - trial.removal_rate * (t - t0));
        ns += n;
        cs += c * n;
    }
    e.particle_steps = ns / parts * remaining_steps;
    e.contact_steps = cs / parts * remaining_steps;
    e.remaining_steps = remaining_steps;
}

}  // namespace

WallTimeEstimate estimate_wall_time(Simulation& sim, const scene::Scene& sc, const EstimateOptions& opt) {
    const auto t_start = Clock::now();
    WallTimeEstimate e;
    e.threads = threads_in_use();
    const double dt = sim.dt();
    const double N0 = static_cast<double>(sim.particle_count());
    const ParticleCountModel model = particle_count_model(sc, N0);
    e.steps = std::round(sc.time.end_time / dt);

    const Development dev = development_of(sim, sc);
    const auto max_trial = static_cast<std::uint64_t>(std::max(20.0, 0.5 * e.steps));
    const TrialResult trial = timed_trial(sim, opt.trial_seconds, opt.max_trial_seconds, dev.develop, 20, max_trial,
                                          dev.period);
    e.trial_steps = trial.steps;
    e.trial_seconds = trial.seconds;
    e.trial_particles = trial.late_particles;
    e.trial_contacts = trial.late_contacts;
    e.trial_end_time = trial.end_time;
    e.develop_time = dev.develop;
    e.removal_rate = trial.removal_rate;
    e.removal_window = trial.removal_window;

    measure_contact_cost(sim, sc, opt, e);

    // Cost per particle-step of the most developed state the trial saw (its last third).
    const double t_late = trial.late_seconds / static_cast<double>(std::max<std::uint64_t>(1, trial.late_steps));
    double per_step = 0.0;
    if (trial.late_particles >= 1.0) {
        e.cost.per_particle_step = std::max(0.0, (t_late - e.cost.per_contact_step * trial.late_contacts) /
                                                     trial.late_particles);
    } else {
        // Still empty: the trial measured the fixed cost of a step (meshes, insertion).
        per_step = t_late;
        e.cost.per_particle_step = e.lattice_particle_step;
    }
    extrapolate_rest(trial, dev, model, sim.effects().friction, dt, e);

    // The model is in CPU seconds (robust against other jobs on the machine); wall time follows
    // with the wall/CPU ratio the trial saw (1/share of a core for one thread on a busy machine,
    // below 1 for several threads).
    const double rest_cpu = per_step * e.remaining_steps + e.cost.per_particle_step * e.particle_steps +
                            e.cost.per_contact_step * e.contact_steps;
    e.cpu_seconds = trial.seconds + rest_cpu;
    e.wall_per_cpu = trial.seconds > 0 ? trial.wall_seconds / trial.seconds : 1.0;
    e.trial_wall_seconds = trial.wall_seconds;
    e.seconds = trial.wall_seconds + rest_cpu * e.wall_per_cpu;
    if (trial.end_time < dev.develop)
        e.note += "the trial ended before the case developed (CPU budget): extrapolated from an earlier state; ";
    if (!sc.coarse_graining.empty()) e.note += "[[cg]] sampling not included; ";
    e.calibration_seconds = seconds_since(t_start);
    return e;
}

void print_wall_time_estimate(const WallTimeEstimate& e, std::ostream& out) {
    std::ostringstream s;
    s << std::setprecision(3);
    s << "wall time       estimated_wall_seconds=" << e.seconds << " (stepping loop, " << e.threads << " thread(s))\n";
    s << "  cpu time      estimated_cpu_seconds=" << e.cpu_seconds << "; wall/CPU = " << e.wall_per_cpu
      << " during the calibration (> 1: other jobs share the cores; the wall estimate assumes the same load)\n";
    s << "  trial         the case itself to t = " << e.trial_end_time << " s: " << e.trial_steps << " steps in "
      << e.trial_seconds << " s CPU, " << e.trial_wall_seconds
      << " s wall (counted in the estimate); last third: " << e.trial_particles << " particles, " << e.trial_contacts
      << " contacts\n";
    s << "  rest          " << e.remaining_steps << " steps: " << e.particle_steps << " particle-steps x "
      << e.cost.per_particle_step << " s + " << e.contact_steps << " contact-steps x " << e.cost.per_contact_step
      << " s (CPU)\n";
    s << "  micro-run     static lattices of 512 particles: " << e.lattice_particle_step << " s per particle-step, "
      << e.cost.per_contact_step << " s per contact-step (CPU)\n";
    if (e.removal_rate > 0)
        s << "  removal       " << e.removal_rate << " particles/s leaving (over the last " << e.removal_window
          << " s of the trial), continued to the end\n";
    if (e.settle_time > 0 && e.trial_end_time < e.settle_time)
        s << "  contacts      rising to " << e.settled_contacts_per_particle << " per particle by t = " << e.settle_time
          << " s (fall under gravity)\n";
    s << "  calibration   " << e.calibration_seconds << " s";
    if (!e.note.empty()) s << "; " << e.note;
    s << "\n";
    out << s.str();
}

}  // namespace screwdem::sim
