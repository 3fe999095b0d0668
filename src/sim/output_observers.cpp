// The observers that write what they see (observers.hpp): time series, snapshots, coarse-grained
// fields, wall stress, checkpoints.

#include <cstdio>
#include <filesystem>

#include "observers.hpp"

namespace screwdem::sim {

void CoarseGrainingObserver::prepare(RunContext& ctx) {
    due_ = !cg_.empty() && cg_.due_next(ctx.sim);
    if (due_) ctx.sim.request_contacts();
}

void CoarseGrainingObserver::sample(RunContext& ctx) {
    if (due_) cg_.sample(ctx.sim);
    due_ = false;
}

void CoarseGrainingObserver::finish(RunContext& ctx, bool failed) {
    (void)failed;  // the averages so far, also of a failed run
    if (!cg_.empty()) cg_.write(ctx.file, ctx.out_dir, ctx.sim.time());
}

TimeSeriesObserver::TimeSeriesObserver(const scene::Scene& scene, const Simulation& sim, FeedRateObserver& feed)
    : feed_(feed),
      schedule_(scene.output.timeseries_interval > 0 ? scene.output.timeseries_interval : scene.time.end_time / 100,
                sim.time(), sim.dt(), sim.step_count() > 0) {}

std::vector<io::SeriesColumn> TimeSeriesObserver::columns(const Simulation& sim) const {
    std::vector<io::SeriesColumn> c = {{"wall_contacts", "1"},     {"momentum_x", "kg m/s"},
                                       {"momentum_y", "kg m/s"},   {"momentum_z", "kg m/s"},
                                       {"removed_count", "1"},     {"inserted_count", "1"},
                                       {"removed_mass", "kg"},     {"neighbour_rebuilds", "1"},
                                       {"box_walls_force_x", "N"}, {"box_walls_force_y", "N"},
                                       {"box_walls_force_z", "N"}, {"mass_present", "kg"}};
    feed_.add_columns(c);
    for (std::size_t k = 0; k < sim.mesh_count(); ++k)
        for (const char* q : {"force_x", "force_y", "force_z"})
            c.push_back({"mesh_" + sim.mesh_name(k) + "_" + q, "N"});
    for (std::size_t k = 0; k < sim.mesh_count(); ++k)
        for (const char* q : {"torque_x", "torque_y", "torque_z"})
            c.push_back({"mesh_" + sim.mesh_name(k) + "_" + q, "N m"});
    return c;
}

void TimeSeriesObserver::initialise(RunContext& ctx) {
    // A fresh run samples t = 0 (the set-up evaluation has the elastic energy); a restart's first
    // row was written by the run that wrote the checkpoint.
    if (ctx.restarted) return;
    row(ctx);
    schedule_.advance(ctx.sim.time(), ctx.sim.dt());
}

void TimeSeriesObserver::prepare(RunContext& ctx) {
    if (schedule_.due(ctx.sim.time() + ctx.sim.dt(), ctx.sim.dt())) ctx.sim.request_energy();
}

void TimeSeriesObserver::sample(RunContext& ctx) {
    if (schedule_.take(ctx.sim.time(), ctx.sim.dt())) row(ctx);
}

void TimeSeriesObserver::finish(RunContext& ctx, bool failed) {
    if (!failed) row(ctx);
}

void TimeSeriesObserver::row(RunContext& ctx) {
    Simulation& sim = ctx.sim;
    if (sim.step_count() == last_row_step_) return;  // never the same row twice
    last_row_step_ = sim.step_count();
    const Diagnostics d = sim.diagnostics();
    max_overlap_seen_ = std::max(max_overlap_seen_, d.max_overlap_ratio);
    io::TimeSample t;
    t.time = sim.time();
    t.step = sim.step_count();
    t.kinetic_energy = d.kinetic_energy;
    t.rotational_energy = d.rotational_energy;
    t.elastic_energy = d.elastic_energy;
    t.contact_count = d.contacts;
    t.max_overlap_ratio = d.max_overlap_ratio;
    t.particles_present = sim.particle_count();
    double removed_mass = 0;
    for (std::uint32_t k = 0; k < ctx.scene.outlets.size(); ++k) removed_mass += sim.remover().removed_mass(k);
    std::vector<double> extra = {static_cast<double>(d.wall_contacts),
                                 d.momentum.x,
                                 d.momentum.y,
                                 d.momentum.z,
                                 static_cast<double>(sim.remover().removed_count()),
                                 static_cast<double>(sim.inserted_count()),
                                 removed_mass,
                                 static_cast<double>(sim.rebuild_count()),
                                 d.box_wall_force.x,
                                 d.box_wall_force.y,
                                 d.box_wall_force.z};
    double mass_present = 0;
    for (double m : sim.particles().mass) mass_present += m;
    extra.push_back(mass_present);
    feed_.on_row(sim, mass_present, extra);
    for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
        const Vec3 f = sim.mesh_load(k).first;
        extra.insert(extra.end(), {f.x, f.y, f.z});
    }
    for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
        const Vec3 q = sim.mesh_load(k).second;
        extra.insert(extra.end(), {q.x, q.y, q.z});
    }
    ctx.file.append_sample(t, extra);
    feed_.write_removed(ctx);
}

void SnapshotObserver::initialise(RunContext& ctx) {
    // A run resumed in its own folder has the start snapshot already; a restart into a new folder
    // starts that file with one.
    if (!ctx.resume) write(ctx);
    snapshots_.advance(ctx.sim);
}

void SnapshotObserver::sample(RunContext& ctx) {
    if (!snapshots_.due(ctx.sim)) return;
    write(ctx);
    snapshots_.advance(ctx.sim);
}

void SnapshotObserver::finish(RunContext& ctx, bool failed) {
    (void)failed;  // the last state is always written: after a failure it shows what went wrong
    write(ctx);
}

void SnapshotObserver::write(RunContext& ctx) {
    if (ctx.sim.step_count() == last_step_) return;  // never the same snapshot twice
    last_step_ = ctx.sim.step_count();
    snapshots_.write(ctx.file, ctx.sim);
    for (std::size_t k = 0; k < ctx.sim.mesh_count(); ++k)
        ctx.file.add_mesh_frame(ctx.sim.mesh_in_world(k), ctx.sim.time());
}

void WallStressObserver::finish(RunContext& ctx, bool failed) {
    (void)failed;
    const Simulation& sim = ctx.sim;
    for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
        const WallStressProfile w = sim.mesh_stress(k);
        if (w.axial_bins == 0) continue;
        const std::string g = "/walls/" + sim.mesh_name(k) + "/";
        const std::vector<io::Attribute> a = {{"samples", static_cast<std::int64_t>(w.samples)},
                                              {"axial_min", w.axial_min},
                                              {"axial_max", w.axial_max},
                                              {"layout", std::string("[axial bin][angular bin over 0..2pi)")}};
        const std::vector<std::size_t> dims = {w.axial_bins, w.angular_bins};
        auto with_units = [&](const char* u) {
            auto b = a;
            b.push_back({"units", std::string(u)});
            return b;
        };
        ctx.file.write_dataset(g + "normal_stress", dims, w.normal_stress, with_units("Pa"));
        ctx.file.write_dataset(g + "shear_stress", dims, w.shear_stress, with_units("Pa"));
        ctx.file.write_dataset(g + "area", dims, w.area, with_units("m^2"));
    }
}

CheckpointObserver::CheckpointObserver(const scene::Scene& scene, const Simulation& sim,
                                       const std::vector<std::unique_ptr<Observer>>& observers, std::string case_text)
    : observers_(observers),
      case_text_(std::move(case_text)),
      schedule_(scene.output.checkpoint_interval, sim.time(), sim.dt(), true) {}

void CheckpointObserver::sample(RunContext& ctx) {
    if (schedule_.take(ctx.sim.time(), ctx.sim.dt())) write(ctx);
}

void CheckpointObserver::finish(RunContext& ctx, bool failed) {
    if (!failed) write(ctx);  // a stop on request continues from it (--restart)
}

void CheckpointObserver::write(RunContext& ctx) {
    // The averaged fields and wall stresses are written at the end of the run (also a stopped or
    // failed one), not here: their sums are in the checkpoint, and rewriting datasets at every
    // checkpoint gave a kill many chances to leave a group that can no longer be written.
    for (const auto& o : observers_) o->flush(ctx);
    io::Checkpoint c = ctx.sim.checkpoint();
    for (const auto& o : observers_) o->save(c);
    c.case_text = case_text_;
    char name[64];
    std::snprintf(name, sizeof name, "step%012llu.ckpt", static_cast<unsigned long long>(c.step));
    io::write_checkpoint((std::filesystem::path(ctx.out_dir) / "checkpoints" / name).string(), c);
}

}  // namespace screwdem::sim
