#include "checkpoint_state.hpp"

#include <cmath>
#include <iostream>
#include <limits>
#include <span>

#include "dynamics.hpp"
#include "screwdem/core/error.hpp"
#include "sim_state.hpp"

namespace screwdem::sim {

namespace {

/// Writes the scalar fields of a component: f(key, value) for each, under `prefix` + key.
struct Saver {
    io::Checkpoint& c;
    std::string prefix;
    void operator()(const char* key, const double& v) const { c.accumulators[prefix + key] = v; }
    void operator()(const char* key, const std::uint64_t& v) const { put(key, static_cast<double>(v)); }
    void operator()(const char* key, const bool& v) const { put(key, v ? 1.0 : 0.0); }
    /// A value written only when it is finite (absent from older checkpoints and unset runs).
    void optional(const char* key, const double& v) const {
        if (std::isfinite(v)) put(key, v);
    }
    void put(const char* key, double v) const { c.accumulators[prefix + key] = v; }
};

/// Reads them back: a key the checkpoint lacks reads as 0; an optional one keeps its value.
struct Loader {
    const io::Checkpoint& c;
    std::string prefix;
    bool has(const char* key) const { return c.accumulators.count(prefix + key) > 0; }
    double get(const char* key) const {
        const auto it = c.accumulators.find(prefix + key);
        return it == c.accumulators.end() ? 0.0 : it->second;
    }
    void operator()(const char* key, double& v) const { v = get(key); }
    void operator()(const char* key, std::uint64_t& v) const { v = static_cast<std::uint64_t>(get(key)); }
    void operator()(const char* key, bool& v) const { v = get(key) != 0.0; }
    void optional(const char* key, double& v) const {
        if (has(key)) v = get(key);
    }
};

std::string indexed(const char* name, std::size_t k) { return std::string(name) + "." + std::to_string(k) + "."; }

/// The neighbour build a restart repeats, and the integrator and sort bookkeeping around it.
struct NeighbourScalars {
    bool closing_kick_pending = false;  ///< v and ω at the half step (leapfrog form, SimState)
    std::uint64_t build_count = 0, sort_count = 0, next_sort_step = 0;
    double displacement_bound = 0.0;  ///< [m]
    double reference_speed = 0.0;     ///< of the kinematic skins [m/s]
};
template <class F>
void fields(NeighbourScalars& n, const F& f) {
    f("integrator.closing_kick_pending", n.closing_kick_pending);
    f("neighbour.build_count", n.build_count);
    f("neighbour.sort_count", n.sort_count);
    f("next_sort_step", n.next_sort_step);
    f("neighbour.displacement_bound", n.displacement_bound);
    f("neighbour.reference_speed", n.reference_speed);
}

/// The radii that set dt, skin and cell size (so that a restart needs no re-import).
template <class F>
void fields(SetupRadii& r, const F& f) {
    f("setup.min_radius", r.min);
    f("setup.max_radius", r.max);
    f("setup.mean_radius", r.mean);
}

template <class F>
void fields(FillSummary& s, const F& f) {
    f("particles", s.particles);
    f("volume_fraction", s.volume_fraction);
    f("max_overlap_ratio", s.max_overlap_ratio);
    f("free_volume", s.free_volume);
}

template <class F>
void fields(RateInserter::State& r, const F& f) {
    f("last_time", r.last_time);
    f("inserted_mass", r.inserted_mass);
    f("owed_mass", r.owed_mass);
    f("pending_radius", r.pending_radius);
    f.optional("level", r.level);
}

/// Outlet totals: two counts and one mass per outlet.
void save_remover(const Remover::State& r, io::Checkpoint& c) {
    const Saver f{c, ""};
    f("removed", r.removed);
    f("lost", r.lost);
    for (std::size_t k = 0; k < r.removed_mass.size(); ++k)
        f(("removed_mass." + std::to_string(k)).c_str(), r.removed_mass[k]);
}
Remover::State load_remover(const io::Checkpoint& c, std::size_t outlets) {
    const Loader f{c, ""};
    Remover::State r;
    f("removed", r.removed);
    f("lost", r.lost);
    r.removed_mass.assign(outlets, 0.0);
    for (std::size_t k = 0; k < outlets; ++k) f(("removed_mass." + std::to_string(k)).c_str(), r.removed_mass[k]);
    return r;
}

std::vector<double> flatten(const std::vector<Vec3>& v) {
    std::vector<double> out;
    out.reserve(3 * v.size());
    for (const Vec3& x : v) out.insert(out.end(), {x.x, x.y, x.z});
    return out;
}
std::vector<Vec3> unflatten(const std::vector<double>& a) {
    std::vector<Vec3> out(a.size() / 3);
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = {a[3 * i], a[3 * i + 1], a[3 * i + 2]};
    return out;
}
std::string candidate_key(std::size_t k) { return "mesh." + std::to_string(k) + ".candidate_reference"; }
constexpr const char* positions_key = "neighbour.positions_at_build";
constexpr const char* allowance_key = "neighbour.allowance_at_build";

/// Wall stress bins are averages over the whole run: their sums go into the checkpoint so that
/// a restarted run's averages still cover the time before the restart.
void save_wall_stress(const SimState& s, io::Checkpoint& c) {
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
        const auto& bins = s.meshes[k].stress;
        if (!bins) continue;
        const Saver f{c, indexed("mesh_stress", k)};
        f("samples", bins->samples());
        f.put("bins", static_cast<double>(bins->size()));
        for (std::size_t b = 0; b < bins->size(); ++b) {
            f(("normal." + std::to_string(b)).c_str(), bins->normal_sums()[b]);
            f(("shear." + std::to_string(b)).c_str(), bins->shear_sums()[b]);
        }
    }
}
void load_wall_stress(SimState& s, const io::Checkpoint& c) {
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
        auto& bins = s.meshes[k].stress;
        if (!bins) continue;
        const Loader f{c, indexed("mesh_stress", k)};
        if (!f.has("samples")) {
            std::cerr << "warning: the checkpoint has no wall stress sums for mesh " << k
                      << " (written without stress bins, or by an older screwdem): its stress averages "
                         "cover only the time after the restart, t >= "
                      << c.time << " s\n";
            continue;
        }
        std::vector<double> normal(bins->size()), shear(bins->size());
        for (std::size_t b = 0; b < bins->size(); ++b) {
            f(("normal." + std::to_string(b)).c_str(), normal[b]);
            f(("shear." + std::to_string(b)).c_str(), shear[b]);
        }
        std::uint64_t samples = 0;
        f("samples", samples);
        if (static_cast<std::size_t>(f.get("bins")) != bins->size() || !bins->restore_sums(samples, normal, shear))
            std::cerr << "warning: the stress binning of mesh " << k << " changed since the checkpoint ("
                      << f.get("bins") << " bins, now " << bins->size()
                      << "): its stress averages cover only the time after the restart, t >= " << c.time << " s\n";
    }
}

/// Insertion bookkeeping: the generator, the count, the fills' results and each rate inserter.
void save_insertion(const SimState& s, io::Checkpoint& c) {
    c.rng_states["insertion"] = io::rng_state(s.rng);
    Saver{c, ""}("inserted", s.inserted);
    SetupRadii radii{s.setup_min_radius, s.setup_max_radius, s.setup_mean_radius};
    fields(radii, Saver{c, ""});
    for (FillSummary f : s.fill_summaries) fields(f, Saver{c, indexed("fill", f.insertion)});
    for (std::size_t k = 0; k < s.rate_inserters.size(); ++k) {
        RateInserter::State r = s.rate_inserters[k].state();
        if (!s.rate_inserters[k].level_controlled()) r.level = std::numeric_limits<double>::quiet_NaN();
        fields(r, Saver{c, indexed("rate_insertion", k)});
    }
}
void load_insertion(SimState& s, const io::Checkpoint& c) {
    if (auto it = c.rng_states.find("insertion"); it != c.rng_states.end()) io::restore_rng(s.rng, it->second);
    Loader{c, ""}("inserted", s.inserted);
    s.fill_summaries.clear();
    for (std::size_t k = 0; k < s.scene.insertions.size(); ++k) {
        const Loader f{c, indexed("fill", k)};
        if (!f.has("volume_fraction")) continue;
        FillSummary summary;
        summary.insertion = k;
        fields(summary, f);
        s.fill_summaries.push_back(summary);
    }
    for (std::size_t k = 0; k < s.rate_inserters.size(); ++k) {
        RateInserter::State r = s.rate_inserters[k].state();
        fields(r, Loader{c, indexed("rate_insertion", k)});
        s.rate_inserters[k].restore(r);
    }
}

/// A checkpoint of format 1 or 2 was written right after a rebuild at the full step: build here.
void rebuild_for_old_checkpoint(SimState& s, const io::Checkpoint& c) {
    s.neighbours->build(s.store, s.list);
    s.displacement_bound = 0.0;
    if (s.meshes.size() > 0) {
        s.meshes.move_to(s.time);
        s.meshes.rebuild(s.store, s.skin, s.step);
    }
    import_mesh_history(s.meshes, c.mesh_history, s.scene.source_file);
    s.dynamics->import_history(s, c);
}

/// The mesh candidate rows at their checkpointed body-frame centres (the very rows and allowances
/// of the interrupted run); without them (an older checkpoint) rows built here: exact, though not
/// the rows the interrupted run had.
void restore_mesh_rows(SimState& s, const io::Checkpoint& c) {
    s.meshes.move_to(s.time);
    std::vector<std::vector<Vec3>> refs(s.meshes.size());
    for (std::size_t k = 0; k < s.meshes.size(); ++k) {
        const auto it = c.arrays.find(candidate_key(k));
        if (it == c.arrays.end() || it->second.size() != 3 * s.store.size()) {
            s.meshes.rebuild(s.store, s.skin, s.step);
            return;
        }
        refs[k] = unflatten(it->second);
    }
    s.meshes.restore(refs, s.store.radius, s.skin);
}

/// The last build again, from its positions and with its allowances and at its wall pose: the same
/// pair list, wall candidates and displacement reference as the interrupted run had.
void repeat_build(SimState& s, const io::Checkpoint& c, const NeighbourScalars& n) {
    std::vector<Vec3> now = unflatten(c.arrays.at(positions_key));
    s.store.position.swap(now);
    const auto a0 = c.arrays.find(allowance_key);
    const bool has_allowance = a0 != c.arrays.end() && a0->second.size() == s.store.size();
    s.neighbours->build(s.store, s.list, has_allowance ? std::span<const double>(a0->second) : std::span<const double>());
    s.neighbours->continue_build_count(static_cast<std::size_t>(n.build_count));
    s.neighbours->continue_reference_speed(n.reference_speed);
    s.displacement_bound = n.displacement_bound;
    s.dynamics->import_history(s, c);  // box-wall candidates from the build positions too
    s.store.position.swap(now);
    if (s.meshes.size() > 0) restore_mesh_rows(s, c);
    import_mesh_history(s.meshes, c.mesh_history, s.scene.source_file);
}

}  // namespace

std::optional<SetupRadii> recorded_setup_radii(const io::Checkpoint& c) {
    const Loader f{c, ""};
    if (!f.has("setup.min_radius") || !f.has("setup.max_radius") || !f.has("setup.mean_radius")) return std::nullopt;
    SetupRadii r;
    fields(r, f);
    return r;
}

void save_components(const SimState& s, io::Checkpoint& c) {
    NeighbourScalars n{s.closing_kick_pending, s.neighbours->build_count(), s.sort_count,
                       s.next_sort_step,       s.displacement_bound,        s.neighbours->reference_speed()};
    fields(n, Saver{c, ""});
    // The body-frame centres the mesh candidate rows were built at: restore() rebuilds the very
    // rows (and allowances) from them.
    for (std::size_t k = 0; k < s.meshes.size(); ++k)
        c.arrays[candidate_key(k)] = flatten(s.meshes[k].candidates.reference);
    c.arrays[positions_key] = flatten(s.neighbours->positions_at_build());
    c.arrays[allowance_key] = s.neighbours->allowances();
    s.dynamics->export_history(s, c);
    c.mesh_history = export_mesh_history(s.meshes);
    save_insertion(s, c);
    save_remover(s.remover.state(), c);
    save_wall_stress(s, c);
}

void load_components(SimState& s, const io::Checkpoint& c) {
    NeighbourScalars n;
    fields(n, Loader{c, ""});
    load_wall_stress(s, c);
    load_insertion(s, c);
    s.next_sort_step = n.next_sort_step;
    s.sort_count = n.sort_count;
    s.remover.restore(load_remover(c, s.scene.outlets.size()));
    s.list = {};
    s.last_stats = {};
    s.closing_kick_pending = n.closing_kick_pending;
    const auto x0 = c.arrays.find(positions_key);
    if (x0 == c.arrays.end() || x0->second.size() != 3 * s.store.size()) rebuild_for_old_checkpoint(s, c);
    else repeat_build(s, c, n);
}

using MeshEntry = walls::WallContactHistory<walls::MeshContactHistory>::Entry;
constexpr std::uint32_t mesh_history_values = 6;  // tangential ξ [m], rolling M_k [N m]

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

}  // namespace screwdem::sim
