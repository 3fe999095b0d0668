#include "snapshot_output.hpp"

#include <cmath>
#include <string>

namespace screwdem::sim {

io::ContactList contact_list(const Simulation& sim) {
    const auto& rec = sim.recorded_contacts();
    const auto& p = sim.particles();
    io::ContactList c;
    for (const char* axis : {"x", "y", "z"})
        for (const char* side : {"lo", "hi"}) c.wall_names.push_back(std::string("box_") + axis + "_" + side);
    for (std::size_t k = 0; k < sim.mesh_count(); ++k) c.wall_names.push_back(sim.mesh_name(k));
    c.id_i.reserve(rec.size());
    // The lever arms of the law (contact_law.hpp): c = R − λ δ/2 along the normal, for pairs and
    // walls alike, so that torque = branch × force for each contact without rolling resistance.
    const double lambda = sim.scene().contact.lever_arm == scene::LeverArm::radius_minus_half_overlap ? 1.0 : 0.0;
    for (const auto& r : rec) {
        // The contact point was computed from this position (the forces are the last stage of a
        // step): towards it is −n, n the normal from the partner (or wall) to particle i.
        const Vec3 to_contact = r.point - p.position[r.i];
        const double length = norm(to_contact);
        const Vec3 u = length > 0 ? to_contact / length : Vec3{};
        const Vec3 branch = u * (p.radius[r.i] - 0.5 * lambda * r.overlap);
        if (r.j >= 0) {
            const auto j = static_cast<std::size_t>(r.j);
            c.push_back(p.id[r.i], static_cast<std::int64_t>(p.id[j]), -1, r.point, r.force_on_i, branch,
                        u * -(p.radius[j] - 0.5 * lambda * r.overlap), r.overlap);
        } else {
            c.push_back(p.id[r.i], -1, r.wall, r.point, r.force_on_i, branch, Vec3{}, r.overlap);
        }
    }
    return c;
}

namespace {

/// The step whose time n·dt is nearest to t (rounding half down), as Schedule::due decides.
std::uint64_t step_nearest(double t, double dt) {
    double n = std::max(0.0, std::ceil((t - 0.5 * dt) / dt));
    while (n > 0 && (n - 1) * dt >= t - 0.5 * dt) n -= 1;
    while (n * dt < t - 0.5 * dt) n += 1;
    return static_cast<std::uint64_t>(n);
}

}  // namespace

SnapshotOutput::SnapshotOutput(const scene::Scene& sc, const Simulation& sim, bool restarted)
    : interval_(sc.output.snapshot_interval, sim.time(), sim.dt(), restarted),
      every_steps_(sc.output.snapshot_every_steps),
      contacts_(sc.output.snapshot_contacts) {
    for (double t : sc.output.snapshot_times) {
        const std::uint64_t n = step_nearest(t, sim.dt());
        if (listed_steps_.empty() || n > listed_steps_.back()) listed_steps_.push_back(n);  // close times merge
    }
    const std::uint64_t now = sim.step_count();
    while (next_listed_ < listed_steps_.size() &&
           (listed_steps_[next_listed_] < now || (restarted && listed_steps_[next_listed_] == now)))
        ++next_listed_;
    extras_.force = sc.output.snapshot_force;
    extras_.torque = sc.output.snapshot_torque;
    // The set-up evaluation of a fresh run recorded the contacts of step 0 (Simulation::setup).
    if (contacts_ && !restarted && now == 0) recorded_step_ = 0;
}

bool SnapshotOutput::due_at(std::uint64_t step, double dt) const {
    const double t = static_cast<double>(step) * dt;  // as Simulation::time()
    return interval_.due(t, dt) || (every_steps_ > 0 && step % every_steps_ == 0) ||
           (next_listed_ < listed_steps_.size() && listed_steps_[next_listed_] <= step);
}

void SnapshotOutput::prepare(Simulation& sim, std::uint64_t final_step) {
    if (!contacts_) return;
    const std::uint64_t next = sim.step_count() + 1;
    if (next == final_step || due_at(next, sim.dt())) {
        sim.request_contacts();
        recorded_step_ = next;
    }
}

bool SnapshotOutput::due(const Simulation& sim) const { return due_at(sim.step_count(), sim.dt()); }

void SnapshotOutput::advance(const Simulation& sim) {
    const std::uint64_t now = sim.step_count();
    interval_.take(sim.time(), sim.dt());
    while (next_listed_ < listed_steps_.size() && listed_steps_[next_listed_] <= now) ++next_listed_;
}

void SnapshotOutput::write(io::RunFile& file, const Simulation& sim) {
    io::SnapshotExtras e = extras_;
    io::ContactList list;
    if (contacts_ && recorded_step_ == sim.step_count()) {
        list = contact_list(sim);
        e.contacts = &list;
    }
    file.append_snapshot(sim.time(), sim.step_count(), sim.particles(), e);
}

}  // namespace screwdem::sim
