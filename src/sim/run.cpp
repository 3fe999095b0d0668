#include "screwdem/sim/run.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <map>
#include <optional>
#include <sstream>
#include <time.h>
#include <unordered_map>

#include "screwdem/core/error.hpp"
#include "screwdem/core/stop.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/io/atomic_file.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/io/json.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/measure/feed_rate.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/sim/memory_check.hpp"
#include "screwdem/sim/build_info.hpp"
#include "screwdem/sim/case_warnings.hpp"
#include "screwdem/sim/feed_rate_recompute.hpp"
#include "screwdem/sim/run_summary.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/sim/terminal_report.hpp"
#include "screwdem/sim/wall_time_estimate.hpp"
#include "cg_output.hpp"
#include "schedule.hpp"
#include "snapshot_output.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::sim {

namespace fs = std::filesystem;

namespace {

int thread_count() {
#ifdef SCREWDEM_HAVE_OPENMP
    return omp_get_max_threads();
#else
    return 1;
#endif
}

std::string human_bytes(double b) {
    const char* unit[] = {"B", "KiB", "MiB", "GiB"};
    int k = 0;
    while (b >= 1024 && k < 3) { b /= 1024; ++k; }
    std::ostringstream s;
    s << std::fixed << std::setprecision(1) << b << " " << unit[k];
    return s.str();
}

std::string human_seconds(double t) {
    std::ostringstream s;
    if (t < 120) s << std::fixed << std::setprecision(0) << t << " s";
    else if (t < 7200) s << std::fixed << std::setprecision(1) << t / 60 << " min";
    else s << std::fixed << std::setprecision(1) << t / 3600 << " h";
    return s.str();
}

/// CPU time of the process, all threads [s] (for the ETA: independent of other jobs' load).
double process_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

/// Newest checkpoint file in <dir>/checkpoints, or "".
std::string newest_checkpoint(const std::string& dir) {
    const fs::path d = fs::path(dir) / "checkpoints";
    std::string best;
    if (!fs::is_directory(d)) return best;
    for (const auto& e : fs::directory_iterator(d))
        if (e.path().extension() == ".ckpt" && e.path().filename().string() > fs::path(best).filename().string())
            best = e.path().string();
    return best;
}

/// The barrel of the first fixed mesh generated as "barrel": its cylinder x0 ≤ x ≤ x0 + L, r ≤ R_b
/// is the hold-up region of the feed-rate mass balance. Empty when the case has no such mesh.
std::optional<geometry::BarrelParams> holdup_barrel(const scene::Scene& sc) {
    for (const auto& m : sc.meshes) {
        if (m.generator != "barrel" || m.motion != scene::MeshWallSpec::Motion::fixed) continue;
        geometry::BarrelParams b;  // defaults as the generator's; the values were validated when it ran
        for (const auto& [k, v] : m.generator_parameters) {
            if (k == "x0") b.x0 = std::stod(v);
            else if (k == "radius") b.radius = std::stod(v);
            else if (k == "length") b.length = std::stod(v);
        }
        return b;
    }
    return std::nullopt;
}

}  // namespace

void check_case(const scene::Scene& sc, std::ostream& out) {
    const Simulation sim(sc);
    check_case(sim, sc, out);
}

void check_case(const Simulation& sim, const scene::Scene& sc, std::ostream& out) {
    if (sc.time.dt == 0) scene::check_output_intervals(sc.output, sim.dt(), "time.rayleigh_fraction");
    const auto& ts = sim.time_scales();
    const auto& p = sim.particles();
    const double steps = sc.time.end_time / sim.dt();
    out << "case            " << sc.source_file << (sc.title.empty() ? "" : "  (" + sc.title + ")") << "\n";
    out << "particles       " << p.size() << " at start";
    if (!sc.outlets.empty()) out << ", " << sc.outlets.size() << " outlet(s)";
    out << "\n";
    out << "contact law     " << sim.law_description() << "\n";
    out << "effects         " << sim.effects().describe() << "\n";
    out << std::setprecision(4);
    out << "time step       dt = " << sim.dt() << " s\n";
    out << "Rayleigh time   t_R = " << ts.rayleigh_time << " s   (dt/t_R = " << sim.dt() / ts.rayleigh_time << ")\n";
    out << "contact time    t_c = " << ts.contact_time << " s at " << sc.time.max_impact_speed
        << " m/s   (dt/t_c = " << sim.dt() / ts.contact_time << ")\n";
    out << "stability limit dt <= " << ts.stability_limit << " s\n";
    out << "run             " << sc.time.end_time << " s = " << static_cast<std::uint64_t>(steps + 0.5) << " steps\n";
    out << "memory          " << human_bytes(static_cast<double>(sim.memory_bytes())) << " (estimate at start)\n";
    double r_present = 0.0;
    for (std::size_t i = 0; i < p.size(); ++i) r_present = std::max(r_present, p.radius[i]);
    for (const std::string& w : opening_pinch_warnings(sc, largest_particle_diameter(sc, r_present))) out << w << "\n";
    for (const std::string& w : feed_rate_window_warnings(sc, p.size())) out << w << "\n";
    out << "check: OK\n" << std::flush;  // before the estimate: a reader of a pipe sees the report at once
}

namespace {

/// What a run leaves in its output folder (summary.json, checkpoints, run.h5, ...), or "".
std::string previous_run_in(const fs::path& dir) {
    std::size_t checkpoints = 0;
    if (fs::is_directory(dir / "checkpoints"))
        for (const auto& e : fs::directory_iterator(dir / "checkpoints")) checkpoints += e.path().extension() == ".ckpt";
    std::string what;
    for (const char* f : {"run.h5", "summary.json"})
        if (fs::exists(dir / f)) what += std::string(what.empty() ? "" : ", ") + f;
    if (checkpoints > 0) what += (what.empty() ? "" : ", ") + std::to_string(checkpoints) + " checkpoint(s)";
    return what;
}

/// Removes the files a run writes (not anything else the folder may hold).
void clear_previous_run(const fs::path& dir) {
    for (const char* f : {"run.h5", "run.xmf", "summary.json", "case.toml", "fields.xmf"}) fs::remove(dir / f);
    if (fs::is_directory(dir / "checkpoints"))
        for (const auto& e : fs::directory_iterator(dir / "checkpoints"))
            if (e.path().extension() == ".ckpt" || e.path().filename().string().find(".ckpt.tmp.") != std::string::npos)
                fs::remove(e.path());
}

/// The resolved case text followed by the content hashes of the files it reads (particles,
/// meshes): what a checkpoint records and a restart compares key by key.
std::string case_identity(const scene::Scene& sc) {
    std::ostringstream t;
    t << sc.resolved_toml << "\n[content_hashes]\n";
    auto hash_of = [](const std::string& path) {
        std::string bytes;
        try {
            bytes = io::read_whole_file(path);
        } catch (const InputError&) {
            return std::string("unreadable");  // reported by the set-up, which reads it too
        }
        char h[64];
        std::snprintf(h, sizeof h, "fnv1a64:%016llx (%zu bytes)",
                      static_cast<unsigned long long>(io::fnv1a64(bytes.data(), bytes.size())), bytes.size());
        return std::string(h);
    };
    for (std::size_t k = 0; k < sc.imports.size(); ++k)
        t << "\"import." << k << "\" = \"" << hash_of(sc.imports[k].file) << "\"\n";
    for (std::size_t k = 0; k < sc.meshes.size(); ++k)
        if (!sc.meshes[k].file.empty()) t << "\"mesh." << k << "\" = \"" << hash_of(sc.meshes[k].file) << "\"\n";
    return t.str();
}

}  // namespace

int run_case(const scene::Scene& sc, const RunOptions& opt, std::ostream& out, std::ostream& err) {
    fs::create_directories(opt.out_dir);
    // A folder that holds another run is not written into unless asked (its checkpoints would be
    // mixed with the new run's, and a later --restart would continue the wrong run).
    const bool in_place = !opt.restart_dir.empty() && fs::exists(opt.restart_dir) &&
                          fs::equivalent(fs::path(opt.out_dir), fs::path(opt.restart_dir));
    if (!in_place) {
        if (const std::string previous = previous_run_in(opt.out_dir); !previous.empty()) {
            if (!opt.overwrite)
                throw InputError({opt.out_dir}, "--out",
                                 "the output folder already holds a run (" + previous + ")",
                                 "choose another --out, continue that run with --restart " + opt.out_dir +
                                     ", or add --overwrite to replace it");
            clear_previous_run(opt.out_dir);
            err << "note: --overwrite: removed the previous run in '" << opt.out_dir << "' (" << previous << ")\n";
        }
    }
    fs::create_directories(fs::path(opt.out_dir) / "checkpoints");
    const std::string identity = case_identity(sc);
    // A restart reads the checkpoint first, so the simulation is set up without importing or
    // generating the particles it is about to replace; the checkpoint is moved in, not copied.
    std::string ck;
    std::optional<io::Checkpoint> restart;
    std::map<std::string, std::vector<double>> restored_flow;  // flow-plane and discharge state of the checkpoint
    bool restored_discharge = false;  // the checkpoint holds the discharge before it
    if (!opt.restart_dir.empty()) {
        ck = newest_checkpoint(opt.restart_dir);
        if (ck.empty())
            throw InputError({opt.restart_dir}, "--restart", "no checkpoint found in '" + opt.restart_dir + "/checkpoints'",
                             "restart from the output folder of a run that wrote checkpoints ([output] checkpoint_interval)");
        restart = io::read_checkpoint(ck);
        // Checkpoints before format version 3 have no case text: the case hash of restore() is
        // then the only check.
        if (!restart->case_text.empty())
            if (const auto d = scene::first_case_difference(restart->case_text, identity, "the checkpoint's case", "this case"))
                throw InputError({ck}, "--restart", "the checkpoint was written by a different case: " + *d,
                                 "restart with the case file, --set overrides and particle/mesh files of the original "
                                 "run (only title, time.end_time and [output] may change), or start a new run with "
                                 "another --out");
    }
    const auto wall_start = std::chrono::steady_clock::now();
    if (!restart) check_memory(sc, opt.force);
    Simulation sim = restart ? Simulation(sc, opt.threads, *restart) : Simulation(sc, opt.threads);
    CoarseGrainingOutput cgout(sc, sim);
    // From here on a stop (SIGINT, SIGTERM, the wall-time limit) is acted on by the stepping loop,
    // which writes the last state and a checkpoint; before, there is nothing a stop could lose.
    const stop::Deferred deferred_stops;
    if (sc.time.dt == 0) scene::check_output_intervals(sc.output, sim.dt(), "time.rayleigh_fraction");

    std::uint64_t start_step = 0;
    if (restart) {
        cgout.load(*restart, err);  // CG windows spanning the restart keep the samples before it
        for (const char* k : {"flow.previous_id", "flow.previous_axial", "flow.plane_mass", "flow.crossing_times",
                              "flow.crossing_net_mass", "outlet.removal_times", "outlet.removal_masses", "holdup.times",
                              "holdup.mass", "feeder_holdup.times", "feeder_holdup.mass"})
            if (auto it = restart->arrays.find(k); it != restart->arrays.end()) restored_flow[k] = it->second;
        restored_discharge = restart->arrays.count("outlet.removal_times") > 0;
        sim.restore(std::move(*restart));
        restart.reset();
        start_step = sim.step_count();
        out << "restarted from " << ck << " at t = " << sim.time() << " s (step " << start_step << ")\n";
        if (static_cast<std::uint64_t>(sc.time.end_time / sim.dt() + 0.5) <= start_step) {
            std::ostringstream what, fix;
            what << "time.end_time = " << sc.time.end_time << " s is not after the checkpoint (t = " << sim.time()
                 << " s, step " << start_step << "): there is nothing left to run";
            fix << "continue to a later time, e.g. --set time.end_time=" << 2.0 * sim.time();
            throw InputError(sc.time.where, "time.end_time", what.str(), fix.str());
        }
    }
    const bool resume = !opt.restart_dir.empty() && fs::exists(fs::path(opt.out_dir) / "run.h5") &&
                        fs::equivalent(fs::path(opt.out_dir), fs::path(opt.restart_dir));
    io::write_file_atomically((fs::path(opt.out_dir) / "case.toml").string(), sc.resolved_toml);
    const std::string summary_path = (fs::path(opt.out_dir) / "summary.json").string();
    const std::string start_date = iso8601_utc_now();
    constexpr std::size_t summary_reserve = 32768;
    {
        // A summary that says "running" until the run ends, padded to 32 KiB with trailing white
        // space (valid JSON): the final summary can then be written over it in place even when
        // the disk has filled up meanwhile (a new file would need new blocks).
        io::JsonObject s, c;
        s.set("status", "running");
        c.set("file", sc.source_file);
        s.set("case", std::move(c));
        std::string text = io::to_json(s);
        if (text.size() < summary_reserve) {
            text.resize(summary_reserve - 1, ' ');
            text += '\n';
        }
        io::write_file_atomically(summary_path, text);
    }

    io::RunFileOptions ro;
    ro.extra_series = {{"wall_contacts", "1"},     {"momentum_x", "kg m/s"}, {"momentum_y", "kg m/s"},
                       {"momentum_z", "kg m/s"},    {"removed_count", "1"},   {"inserted_count", "1"},
                       {"removed_mass", "kg"},      {"neighbour_rebuilds", "1"},
                       {"box_walls_force_x", "N"},  {"box_walls_force_y", "N"}, {"box_walls_force_z", "N"}};
    ro.extra_series.push_back({"mass_present", "kg"});
    const auto barrel = holdup_barrel(sc);
    if (barrel) ro.extra_series.push_back({"holdup_barrel_mass", "kg"});
    for (std::size_t k = 0; k < sc.output.flow_planes.size(); ++k)
        ro.extra_series.push_back({"plane_" + std::to_string(k) + "_mass", "kg"});
    for (std::size_t k = 0; k < sim.mesh_count(); ++k)
        for (const char* q : {"force_x", "force_y", "force_z"}) ro.extra_series.push_back({"mesh_" + sim.mesh_name(k) + "_" + q, "N"});
    for (std::size_t k = 0; k < sim.mesh_count(); ++k)
        for (const char* q : {"torque_x", "torque_y", "torque_z"}) ro.extra_series.push_back({"mesh_" + sim.mesh_name(k) + "_" + q, "N m"});
    if (resume) {
        // Continue the same run.h5: rows after the checkpoint (written by the stopped run) are cut.
        ro.resume = true;
        ro.resume_step = sim.step_count();
        ro.resume_time = sim.time();
    }
    io::RunFile rf(opt.out_dir, ro);
    rf.set_root_attribute({"screwdem_version", build_info().version});
    rf.set_root_attribute({"screwdem_commit", build_info().commit});
    rf.set_root_attribute({"case_hash", sim.case_hash()});
    rf.set_root_attribute({"dt", sim.dt()});

    const double end = sc.time.end_time, dt = sim.dt();
    // A restart continues the grid after its step; a fresh run starts with t = 0 (no checkpoint at 0).
    const bool restarted = start_step > 0;
    SnapshotOutput snapshots(sc, sim, restarted);
    Schedule series(sc.output.timeseries_interval > 0 ? sc.output.timeseries_interval : end / 100, sim.time(), dt, restarted),
        ckpt(sc.output.checkpoint_interval, sim.time(), dt, true);
    const double log_every = sc.output.log_interval > 0 ? sc.output.log_interval : 5.0;
    if (!(end / dt < 1e15))
        throw InputError(sc.time.where, "time.end_time",
                         "time.end_time / dt = " + std::to_string(end / dt) + " steps: more than 10^15, the run cannot end",
                         "shorten time.end_time or enlarge the time step");
    const std::uint64_t total_steps = static_cast<std::uint64_t>(end / dt + 0.5);

    double max_overlap_seen = 0.0;
    std::vector<double> removal_times, removal_masses;  // outlet discharge, for the feed-rate statistics
    measure::HoldUpSeries holdup;                       // mass inside the barrel, for the mass balance
    if (restored_flow["holdup.times"].size() == restored_flow["holdup.mass"].size()) {
        holdup.times = restored_flow["holdup.times"];
        holdup.mass = restored_flow["holdup.mass"];
    }
    // The feeder's whole hold-up (hopper + barrel: every particle present), with a barrel: a hopper
    // that fills or drains changes the feed without changing the barrel's hold-up.
    measure::HoldUpSeries feeder_holdup;
    if (restored_flow["feeder_holdup.times"].size() == restored_flow["feeder_holdup.mass"].size()) {
        feeder_holdup.times = restored_flow["feeder_holdup.times"];
        feeder_holdup.mass = restored_flow["feeder_holdup.mass"];
    }
    // Net mass through the axial planes: each sample compares every particle's axial position with
    // its position at the previous sample (periodic axes: minimum-image displacement, every image
    // of a plane counts), so a particle moving less than half the box per sample is counted exactly.
    const int flow_axis = sc.output.flow_axis;
    const std::vector<double>& planes = sc.output.flow_planes;
    std::unordered_map<std::uint64_t, double> previous_axial;
    std::vector<double> plane_mass(planes.size(), 0.0);
    measure::PlaneCrossingSeries crossings;
    crossings.start = sim.time();
    // The discharge record starts at t = 0, also after a restart that carried it over (checkpoints
    // of older screwdem versions did not: then at the checkpoint's time).
    const double record_start = restored_discharge ? 0.0 : sim.time();
    crossings.plane_z = planes;
    if (restored_flow["outlet.removal_times"].size() == restored_flow["outlet.removal_masses"].size()) {
        removal_times = restored_flow["outlet.removal_times"];
        removal_masses = restored_flow["outlet.removal_masses"];
    }
    if (const auto& ids = restored_flow["flow.previous_id"], &ax = restored_flow["flow.previous_axial"],
        &pm = restored_flow["flow.plane_mass"];
        ids.size() == ax.size() && pm.size() == planes.size()) {
        // A restart continues the net mass through the planes and its last sample's positions.
        for (std::size_t i = 0; i < ids.size(); ++i) previous_axial.emplace(static_cast<std::uint64_t>(ids[i]), ax[i]);
        plane_mass = pm;
        crossings.times = restored_flow["flow.crossing_times"];
        crossings.net_mass = restored_flow["flow.crossing_net_mass"];
        if (!crossings.times.empty()) crossings.start = 0.0;
    }
    auto count_crossings = [&] {
        if (planes.empty()) return;
        const auto& p = sim.particles();
        const bool periodic = sc.box.periodic(flow_axis);
        const double L = sc.box.length(flow_axis);
        std::vector<double> interval(planes.size(), 0.0);
        std::unordered_map<std::uint64_t, double> now;
        now.reserve(p.size());
        for (std::size_t i = 0; i < p.size(); ++i) {
            const double x = p.position[i][flow_axis];
            now.emplace(p.id[i], x);
            auto it = previous_axial.find(p.id[i]);
            if (it == previous_axial.end()) continue;
            const double x0 = it->second;
            double d = x - x0;
            if (periodic) d -= L * std::nearbyint(d / L);
            const double x1 = x0 + d;
            for (std::size_t k = 0; k < planes.size(); ++k) {
                double n = 0;
                if (periodic) n = std::floor((x1 - planes[k]) / L) - std::floor((x0 - planes[k]) / L);
                else n = (x0 < planes[k] && x1 >= planes[k]) ? 1.0 : ((x0 >= planes[k] && x1 < planes[k]) ? -1.0 : 0.0);
                interval[k] += n * p.mass[i];
            }
        }
        previous_axial.swap(now);
        for (std::size_t k = 0; k < planes.size(); ++k) plane_mass[k] += interval[k];
        crossings.times.push_back(sim.time());
        crossings.net_mass.insert(crossings.net_mass.end(), interval.begin(), interval.end());
    };
    std::uint64_t last_sample_step = ~std::uint64_t{0};
    auto write_removed = [&] {
        auto recs = sim.take_removed();
        if (recs.empty()) return;
        for (const auto& r : recs)
            if (r.outlet != lost_outlet) {
                removal_times.push_back(r.time);
                removal_masses.push_back(r.mass);
            }
        std::vector<double> rows;
        rows.reserve(recs.size() * 11);
        for (const auto& r : recs)
            rows.insert(rows.end(), {r.time, static_cast<double>(r.id), r.mass, r.radius, r.position.x, r.position.y,
                                     r.position.z, r.velocity.x, r.velocity.y, r.velocity.z,
                                     r.outlet == lost_outlet ? -1.0 : static_cast<double>(r.outlet)});
        rf.append_table_rows("/outlet/removed",
                             {{"time", "s"}, {"id", "1"}, {"mass", "kg"}, {"radius", "m"}, {"x", "m"}, {"y", "m"},
                              {"z", "m"}, {"vx", "m/s"}, {"vy", "m/s"}, {"vz", "m/s"}, {"outlet", "1"}},
                             rows);
    };
    auto sample = [&] {
        if (sim.step_count() == last_sample_step) return;  // never the same row twice
        last_sample_step = sim.step_count();
        const Diagnostics d = sim.diagnostics();
        max_overlap_seen = std::max(max_overlap_seen, d.max_overlap_ratio);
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
        for (std::uint32_t k = 0; k < sc.outlets.size(); ++k) removed_mass += sim.remover().removed_mass(k);
        count_crossings();
        std::vector<double> extra = {static_cast<double>(d.wall_contacts), d.momentum.x, d.momentum.y, d.momentum.z,
                                     static_cast<double>(sim.remover().removed_count()),
                                     static_cast<double>(sim.inserted_count()), removed_mass,
                                     static_cast<double>(sim.rebuild_count()),
                                     d.box_wall_force.x, d.box_wall_force.y, d.box_wall_force.z};
        double mass_present = 0;
        for (double m : sim.particles().mass) mass_present += m;
        extra.push_back(mass_present);
        if (barrel) {
            const auto& p = sim.particles();
            double inside = 0;
            for (std::size_t i = 0; i < p.size(); ++i) {
                const Vec3& x = p.position[i];
                if (x.x >= barrel->x0 && x.x <= barrel->x0 + barrel->length && x.y * x.y + x.z * x.z <= barrel->radius * barrel->radius)
                    inside += p.mass[i];
            }
            extra.push_back(inside);
            holdup.times.push_back(sim.time());
            holdup.mass.push_back(inside);
            feeder_holdup.times.push_back(sim.time());
            feeder_holdup.mass.push_back(mass_present);
        }
        extra.insert(extra.end(), plane_mass.begin(), plane_mass.end());
        for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
            const Vec3 f = sim.mesh_load(k).first;
            extra.insert(extra.end(), {f.x, f.y, f.z});
        }
        for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
            const Vec3 t = sim.mesh_load(k).second;
            extra.insert(extra.end(), {t.x, t.y, t.z});
        }
        rf.append_sample(t, extra);
        write_removed();
    };
    auto write_wall_stress = [&] {
        for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
            const WallStressProfile w = sim.mesh_stress(k);
            if (w.axial_bins == 0) continue;
            const std::string g = "/walls/" + sim.mesh_name(k) + "/";
            const std::vector<io::Attribute> a = {{"samples", static_cast<std::int64_t>(w.samples)},
                                                  {"axial_min", w.axial_min}, {"axial_max", w.axial_max},
                                                  {"layout", std::string("[axial bin][angular bin over 0..2pi)")}};
            const std::vector<std::size_t> dims = {w.axial_bins, w.angular_bins};
            auto with_units = [&](const char* u) { auto b = a; b.push_back({"units", std::string(u)}); return b; };
            rf.write_dataset(g + "normal_stress", dims, w.normal_stress, with_units("Pa"));
            rf.write_dataset(g + "shear_stress", dims, w.shear_stress, with_units("Pa"));
            rf.write_dataset(g + "area", dims, w.area, with_units("m^2"));
        }
    };
    auto write_checkpoint = [&] {
        write_removed();  // every record up to the checkpoint is in run.h5 before it exists
        // The averaged fields and wall stresses are written at the end of the run (also a stopped
        // or failed one), not here: their sums are in the checkpoint, and rewriting datasets at
        // every checkpoint gave a kill many chances to leave a group that can no longer be written.
        auto c = sim.checkpoint();
        cgout.save(c);
        if (!planes.empty()) {
            auto& ids = c.arrays["flow.previous_id"];
            auto& ax = c.arrays["flow.previous_axial"];
            std::vector<std::pair<std::uint64_t, double>> sorted(previous_axial.begin(), previous_axial.end());
            std::sort(sorted.begin(), sorted.end());
            for (const auto& [id, x] : sorted) {
                ids.push_back(static_cast<double>(id));  // ids < 2^53
                ax.push_back(x);
            }
            c.arrays["flow.plane_mass"] = plane_mass;
            c.arrays["flow.crossing_times"] = crossings.times;
            c.arrays["flow.crossing_net_mass"] = crossings.net_mass;
        }
        // The discharge so far, so that the feed-rate statistics of a restarted run cover all of it.
        c.arrays["outlet.removal_times"] = removal_times;
        c.arrays["outlet.removal_masses"] = removal_masses;
        c.arrays["holdup.times"] = holdup.times;
        c.arrays["holdup.mass"] = holdup.mass;
        c.arrays["feeder_holdup.times"] = feeder_holdup.times;
        c.arrays["feeder_holdup.mass"] = feeder_holdup.mass;
        c.case_text = identity;
        char name[64];
        std::snprintf(name, sizeof name, "step%012llu.ckpt", static_cast<unsigned long long>(c.step));
        io::write_checkpoint((fs::path(opt.out_dir) / "checkpoints" / name).string(), c);
    };


    out << "screwdem run " << sc.source_file << " -> " << opt.out_dir << "\n"
        << "  " << sim.particle_count() << " particles, dt = " << dt << " s, " << total_steps << " steps, "
        << thread_count() << " thread(s), law: " << sim.law_description() << "\n"
        << "  effects: " << sim.effects().describe() << "\n" << std::flush;
    for (const std::string& w : feed_rate_window_warnings(sc, sim.particle_count())) err << w << "\n";

    std::uint64_t last_snapshot_step = ~std::uint64_t{0};
    auto snapshot = [&] {
        if (sim.step_count() == last_snapshot_step) return;  // never the same snapshot twice
        last_snapshot_step = sim.step_count();
        snapshots.write(rf, sim);
        for (std::size_t k = 0; k < sim.mesh_count(); ++k) rf.add_mesh_frame(sim.mesh_in_world(k), sim.time());
    };
    // The state at the start: a fresh run samples t = 0 (the set-up evaluation has the elastic
    // energy); a run resumed in its own folder has these outputs already, a restart into a new
    // folder starts that file with a snapshot.
    if (!restarted) {
        sample();
        series.advance(sim.time(), dt);
    }
    if (!resume) snapshot();
    snapshots.advance(sim);

    const auto wall0 = std::chrono::steady_clock::now();
    const double setup_seconds = std::chrono::duration<double>(wall0 - wall_start).count();
    auto last_log = wall0;
    double particle_steps = 0;
    // Stage times of this loop: the simulation's stages (from here on) plus output and CG timed here.
    const StageTimes stages_at_start = sim.stage_times();
    double output_seconds = 0.0, cg_seconds = 0.0;
    EtaEstimate eta(particle_count_model(sc, 0.0), dt, static_cast<double>(total_steps) * dt);
    const double cpu0 = process_cpu_seconds();
    auto removed_so_far = [&] {
        return static_cast<double>(sim.remover().removed_count() + sim.remover().lost_count());
    };
    // Thermo lines (docs/output.md, "Terminal"): every opt.thermo_every steps, else every
    // output.log_interval seconds of wall time; none with --quiet.
    std::uint64_t last_thermo_step = ~std::uint64_t{0};
    auto thermo = [&](double wall) {
        const double frac = static_cast<double>(sim.step_count() - start_step) /
                            std::max<double>(1.0, static_cast<double>(total_steps - start_step));
        eta.record({.wall = wall,
                    .cpu = process_cpu_seconds() - cpu0,
                    .t = sim.time(),
                    .particles = static_cast<double>(sim.particle_count()),
                    .inserted = static_cast<double>(sim.inserted_count()),
                    .removed = removed_so_far(),
                    .particle_steps = particle_steps,
                    .steps = static_cast<double>(sim.step_count() - start_step)});
        last_thermo_step = sim.step_count();
        if (opt.quiet) return;
        out << thermo_line(thermo_row(sim, particle_steps / std::max(wall, 1e-9), frac, eta.remaining())) << "\n"
            << std::flush;
    };
    if (!opt.quiet) out << thermo_header() << "\n";
    thermo(0.0);
    std::string status = "finished", failure;
    int code = 0;
    bool output_failed = false;
    try {
        while (sim.step_count() < total_steps) {
            if (const int sig = stop::requested) {
                status = stop::reason(sig);
                code = stop::exit_code(sig);
                break;
            }
            const double t_next = sim.time() + dt;
            if (series.due(t_next, dt)) sim.request_energy();
            const bool cg_step = !cgout.empty() && cgout.due_next(sim);
            if (cg_step) sim.request_contacts();
            snapshots.prepare(sim, total_steps);
            sim.step();
            StageClock lap;
            if (cg_step) {
                cgout.sample(sim);
                cg_seconds += lap.lap();
            }
            particle_steps += static_cast<double>(sim.particle_count());
            const double t = sim.time();
            if (series.due(t, dt)) { sample(); series.advance(t, dt); }
            else if (sim.step_count() % 200 == 0) write_removed();
            if (snapshots.due(sim)) {
                snapshot();
                snapshots.advance(sim);
            }
            if (ckpt.due(t, dt)) { write_checkpoint(); ckpt.advance(t, dt); }
            if (opt.thermo_every > 0 && sim.step_count() % opt.thermo_every == 0)
                thermo(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count());
            if ((sim.step_count() & 63) == 0) {
                const auto now = std::chrono::steady_clock::now();
                const double wall = std::chrono::duration<double>(now - wall0).count();
                if (opt.max_wall_seconds > 0 && std::chrono::duration<double>(now - wall_start).count() > opt.max_wall_seconds) {
                    status = stop::reason(SIGALRM);
                    code = stop::exit_wall_time;
                    break;
                }
                if (opt.thermo_every == 0 && std::chrono::duration<double>(now - last_log).count() >= log_every) {
                    last_log = now;
                    thermo(wall);
                }
            }
            output_seconds += lap.lap();
        }
    } catch (const SimulationError& e) {
        status = "failed";
        failure = e.what();
        code = 1;
    } catch (const OutputError& e) {
        // Disk full (or similar) while writing run.h5 or a checkpoint: run.h5 keeps everything up
        // to its last completed append, and --restart continues from the last checkpoint written
        // before the failure; nothing more is written to the files that failed.
        status = "failed";
        failure = e.what();
        output_failed = true;
        code = 1;
    }
    const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    StageTimes stages = sim.stage_times();
    stages.pair_forces -= stages_at_start.pair_forces;
    stages.walls -= stages_at_start.walls;
    stages.neighbour -= stages_at_start.neighbour;
    stages.integration -= stages_at_start.integration;
    stages.insertion_outlet -= stages_at_start.insertion_outlet;
    stages.output = output_seconds;
    stages.cg = cg_seconds;
    // The last state, as LIGGGHTS' last thermo line (unless the step grid just printed it).
    if (!opt.quiet && status != "failed" && last_thermo_step != sim.step_count()) thermo(wall);

    // Last state: always written, also after a failure (the snapshot shows what went wrong); a
    // stop on request also writes a checkpoint, from which --restart continues.
    const bool failed = status == "failed";
    if (!output_failed) {
        try {
            if (!failed) sample();
            else write_removed();
            snapshot();
            write_wall_stress();
            if (!cgout.empty()) cgout.write(rf, opt.out_dir, sim.time());
            if (!failed) write_checkpoint();
        } catch (const OutputError& e) {
            status = "failed";
            failure = e.what();
            output_failed = true;
            code = 1;
        }
    }

    if (!output_failed) {
        try {
            rf.close();
        } catch (const OutputError& e) {
            status = "failed";
            failure = e.what();
            output_failed = true;
            code = 1;
        }
    }
    if (output_failed) rf.abandon();

    const Diagnostics d = sim.diagnostics();
    RunFacts rs;
    rs.status = status;
    rs.failure = failure;
    rs.command_line = opt.command_line;
    rs.start_date = start_date;
    rs.case_file = sc.source_file;
    rs.case_title = sc.title;
    rs.case_hash = sim.case_hash();
    rs.contact_law = sim.law_description();
    rs.effects = sim.effects().describe();
    if (start_step > 0) rs.restarted_from = ck;
    rs.steps = sim.step_count();
    rs.first_step = start_step;
    rs.threads = static_cast<std::uint64_t>(thread_count());
    rs.neighbour_rebuilds = sim.rebuild_count();
    rs.particle_sorts = sim.sort_count();
    rs.dt = dt;
    rs.end_time = sc.time.end_time;
    rs.simulated_time = sim.time();
    rs.rayleigh_time = sim.time_scales().rayleigh_time;
    rs.contact_time = sim.time_scales().contact_time;
    rs.particles_present = sim.particle_count();
    rs.particles_inserted = sim.inserted_count();
    rs.fills = sim.fill_summaries();
    rs.particles_removed = sim.remover().removed_count();
    rs.particles_lost = sim.remover().lost_count();
    rs.max_overlap_ratio = std::max(max_overlap_seen, d.max_overlap_ratio);
    rs.kinetic_energy = d.kinetic_energy;
    rs.rotational_energy = d.rotational_energy;
    for (std::size_t k = 0; k < sim.mesh_count(); ++k) {
        const auto motion = k < sc.meshes.size() ? sc.meshes[k].motion : scene::MeshWallSpec::Motion::fixed;
        const auto [force, torque] = sim.mesh_load(k);
        rs.walls.push_back({sim.mesh_name(k),
                            motion == scene::MeshWallSpec::Motion::rotate      ? "rotate"
                            : motion == scene::MeshWallSpec::Motion::translate ? "translate"
                                                                               : "fixed",
                            force, torque});
    }
    for (int a = 0; a < 3; ++a) rs.box_walls |= sc.box.boundary[a] == domain::Boundary::walls;
    rs.box_force = d.box_wall_force;
    rs.cg = !cgout.empty();
    if (rs.cg) {
        rs.cg_samples = cgout.samples();
        rs.cg_seconds = cgout.seconds();
    }
    rs.stages = stages;
    rs.loop_seconds = wall;
    rs.setup_seconds = setup_seconds;
    rs.particle_steps = particle_steps;

    FeedRateFacts ff;
    double feed_start = sc.output.startup_time;
    std::string feed_line;  // printed with the run's last lines
    ff.rotation_period = rotation_period(sc);
    if (!sc.outlets.empty()) {
        // Feed rate through the outlets (docs/feed-rate.md): τ from the first rotating mesh; the
        // statistics start where steady state is detected unless output.startup_time > 0 is given.
        const double tau = ff.rotation_period;
        measure::FeedRateOptions fo;
        fo.start_up = sc.output.startup_time > 0 ? measure::FeedRateOptions::StartUp::given
                                                 : measure::FeedRateOptions::StartUp::detect;
        fo.start_time = sc.output.startup_time;
        fo.origin = record_start;
        fo.end_time = sim.time();
        fo.rotation_period = tau;
        fo.holdup = std::move(holdup);
        fo.feeder_holdup = std::move(feeder_holdup);
        if (tau == 0) fo.windows_in_seconds = {0.01, 0.05, 0.1};
        ff.outlets = true;
        ff.outlet = measure::summarize_feed_rate(removal_times, removal_masses, fo);
        const auto& fr = ff.outlet;
        feed_start = fr.start_time;
        if (start_step > 0 && !restored_discharge)
            ff.restart_note = "restarted from a checkpoint without the discharge record (older screwdem): statistics "
                              "cover the discharge after the restart only";
        feed_line = feed_rate_line(fr);
        if (!(fr.end_time > fr.start_time) || fr.events == 0)
            err << "warning: the feed-rate statistics window (" << fr.start_time << ", " << fr.end_time
                << "] s holds no discharge: " << fr.note << "; the statistics are undefined (null in summary.json)\n";
        else if (!fr.steady)
            err << "warning: feed-rate statistics do not describe a steady state: " << fr.steady_note << "\n";
    }
    if (!planes.empty() && crossings.times.size() > 1) {
        // The first sample only initialises the positions: drop its (zero) interval.
        measure::PlaneCrossingSeries c = crossings;
        c.start = c.times.front();
        c.times.erase(c.times.begin());
        c.net_mass.erase(c.net_mass.begin(), c.net_mass.begin() + static_cast<std::ptrdiff_t>(planes.size()));
        measure::FeedRateOptions fo;
        fo.start_time = feed_start;  // the outlet's (detected or given) start, so the rates compare
        fo.origin = c.start;
        fo.end_time = sim.time();
        fo.rotation_period = ff.rotation_period;
        if (fo.rotation_period == 0) fo.windows_in_seconds = {0.01, 0.05, 0.1};
        ff.planes = measure::summarize_plane_crossings(c, fo);
        ff.plane_positions = planes;
    }
    const io::JsonObject s = run_summary_json(rs, ff);
    try {
        io::write_json_file(summary_path, s);
    } catch (const OutputError&) {
        try {
            io::overwrite_file_in_place(summary_path, io::to_json(s));
        } catch (const OutputError& e) {
            err << "screwdem: summary.json not written: " << e.what() << "\n";
        }
    }

    if (!failed) print_timing_table(stages, wall, out);
    out << status << ": " << sim.step_count() << " steps, t = " << sim.time() << " s, " << human_seconds(wall)
        << " wall, " << std::setprecision(3) << particle_steps / std::max(wall, 1e-9) << " particle-steps/s\n"
        << "outputs in " << opt.out_dir << " (run.h5, run.xmf, summary.json, case.toml, checkpoints/)\n";
    if (!sc.outlets.empty()) {
        double removed_mass = 0;
        for (std::uint32_t k = 0; k < sc.outlets.size(); ++k) removed_mass += sim.remover().removed_mass(k);
        out << "removed " << sim.remover().removed_count() << " particles (" << std::setprecision(4) << removed_mass
            << " kg) through " << sc.outlets.size() << " outlet(s); " << sim.particle_count() << " present\n";
    }
    if (!feed_line.empty()) out << feed_line << "\n";
    if (sim.remover().lost_count() > 0)
        err << "warning: " << sim.remover().lost_count()
            << " particle(s) left the domain through its faces; they are recorded in run.h5 /outlet/removed (outlet = -1)\n";
    if (output_failed)
        err << "screwdem: error: " << failure << "\n  run.h5 holds everything written before; free space, then continue "
            << "from the last checkpoint with --restart " << opt.out_dir << "\n";
    else if (failed) err << "screwdem: simulation stopped: " << failure << "\n";
    else if (code != 0)
        err << "screwdem: " << status << " at t = " << sim.time() << " s; checkpoint written: continue with --restart "
            << opt.out_dir << " (exit code " << code << ")\n";
    return code;
}

}  // namespace screwdem::sim
