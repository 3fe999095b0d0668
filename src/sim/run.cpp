#include "screwdem/sim/run.hpp"

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <iomanip>
#include <optional>
#include <sstream>

#include "observers.hpp"
#include "run_loop.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/core/stop.hpp"
#include "screwdem/io/atomic_file.hpp"
#include "screwdem/io/checkpoint.hpp"
#include "screwdem/io/json.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/build_info.hpp"
#include "screwdem/sim/case_warnings.hpp"
#include "screwdem/sim/memory_check.hpp"
#include "screwdem/sim/run_summary.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/sim/terminal_report.hpp"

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
    while (b >= 1024 && k < 3) {
        b /= 1024;
        ++k;
    }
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
        for (const auto& e : fs::directory_iterator(dir / "checkpoints"))
            checkpoints += e.path().extension() == ".ckpt";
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

/// Refuses a folder that holds another run unless --overwrite (its checkpoints would be mixed with
/// the new run's, and a later --restart would continue the wrong run); with it, clears that run.
void prepare_out_dir(const RunOptions& opt, std::ostream& err) {
    fs::create_directories(opt.out_dir);
    const bool in_place = !opt.restart_dir.empty() && fs::exists(opt.restart_dir) &&
                          fs::equivalent(fs::path(opt.out_dir), fs::path(opt.restart_dir));
    if (!in_place) {
        if (const std::string previous = previous_run_in(opt.out_dir); !previous.empty()) {
            if (!opt.overwrite)
                throw InputError({opt.out_dir}, "--out", "the output folder already holds a run (" + previous + ")",
                                 "choose another --out, continue that run with --restart " + opt.out_dir +
                                     ", or add --overwrite to replace it");
            clear_previous_run(opt.out_dir);
            err << "note: --overwrite: removed the previous run in '" << opt.out_dir << "' (" << previous << ")\n";
        }
    }
    fs::create_directories(fs::path(opt.out_dir) / "checkpoints");
}

/// The newest checkpoint of --restart (its path into `file`), refused when another case wrote it.
std::optional<io::Checkpoint> read_restart(const RunOptions& opt, const std::string& identity, std::string& file) {
    if (opt.restart_dir.empty()) return std::nullopt;
    file = newest_checkpoint(opt.restart_dir);
    if (file.empty())
        throw InputError({opt.restart_dir}, "--restart", "no checkpoint found in '" + opt.restart_dir + "/checkpoints'",
                         "restart from the output folder of a run that wrote checkpoints ([output] checkpoint_interval)");
    io::Checkpoint c = io::read_checkpoint(file);
    // Checkpoints before format version 3 have no case text: the case hash of restore() is then
    // the only check.
    if (!c.case_text.empty())
        if (const auto d = scene::first_case_difference(c.case_text, identity, "the checkpoint's case", "this case"))
            throw InputError({file}, "--restart", "the checkpoint was written by a different case: " + *d,
                             "restart with the case file, --set overrides and particle/mesh files of the original "
                             "run (only title, time.end_time and [output] may change), or start a new run with "
                             "another --out");
    return c;
}

/// Refuses a restart whose end time is not after its checkpoint.
void check_end_after_restart(const scene::Scene& sc, const Simulation& sim) {
    if (static_cast<std::uint64_t>(sc.time.end_time / sim.dt() + 0.5) > sim.step_count()) return;
    std::ostringstream what, fix;
    what << "time.end_time = " << sc.time.end_time << " s is not after the checkpoint (t = " << sim.time()
         << " s, step " << sim.step_count() << "): there is nothing left to run";
    fix << "continue to a later time, e.g. --set time.end_time=" << 2.0 * sim.time();
    throw InputError(sc.time.where, "time.end_time", what.str(), fix.str());
}

constexpr std::size_t summary_reserve = 32768;

/// A summary that says "running" until the run ends, padded to 32 KiB with trailing white space
/// (valid JSON): the final summary can then be written over it in place even when the disk has
/// filled up meanwhile (a new file would need new blocks).
void write_running_summary(const std::string& path, const scene::Scene& sc) {
    io::JsonObject s, c;
    s.set("status", "running");
    c.set("file", sc.source_file);
    s.set("case", std::move(c));
    std::string text = io::to_json(s);
    if (text.size() < summary_reserve) {
        text.resize(summary_reserve - 1, ' ');
        text += '\n';
    }
    io::write_file_atomically(path, text);
}

/// run.h5 with the time-series columns; `resume` continues the file of the same run (rows after
/// the checkpoint, written by the stopped run, are cut).
io::RunFile open_run_file(const RunOptions& opt, const Simulation& sim, const TimeSeriesObserver& series, bool resume) {
    io::RunFileOptions ro;
    ro.extra_series = series.columns(sim);
    if (resume) {
        ro.resume = true;
        ro.resume_step = sim.step_count();
        ro.resume_time = sim.time();
    }
    io::RunFile rf(opt.out_dir, ro);
    rf.set_root_attribute({"screwdem_version", build_info().version});
    rf.set_root_attribute({"screwdem_commit", build_info().commit});
    rf.set_root_attribute({"case_hash", sim.case_hash()});
    rf.set_root_attribute({"dt", sim.dt()});
    return rf;
}

/// The steps to time.end_time (InputError when there are too many to ever end).
std::uint64_t total_steps_of(const scene::Scene& sc, double dt) {
    const double end = sc.time.end_time;
    if (!(end / dt < 1e15))
        throw InputError(sc.time.where, "time.end_time",
                         "time.end_time / dt = " + std::to_string(end / dt) +
                             " steps: more than 10^15, the run cannot end",
                         "shorten time.end_time or enlarge the time step");
    return static_cast<std::uint64_t>(end / dt + 0.5);
}

/// The observers of a run, in the order they are called (made in place: the checkpoint observer
/// holds on to the list).
struct Observers {
    std::vector<std::unique_ptr<Observer>> all;
    CoarseGrainingObserver* cg = nullptr;
    TimeSeriesObserver* series = nullptr;
    FeedRateObserver* feed = nullptr;

    Observers(const scene::Scene& sc, const Simulation& sim, const std::string& identity, std::ostream& err) {
        auto cg_ = std::make_unique<CoarseGrainingObserver>(sc, sim, err);
        auto feed_ = std::make_unique<FeedRateObserver>(sc, sim);
        auto series_ = std::make_unique<TimeSeriesObserver>(sc, sim, *feed_);
        cg = cg_.get();
        feed = feed_.get();
        series = series_.get();
        all.push_back(std::move(cg_));  // first: run_steps times it as the cg stage
        all.push_back(std::move(series_));
        all.push_back(std::move(feed_));
        all.push_back(std::make_unique<SnapshotObserver>(sc, sim, sim.step_count() > 0));
        all.push_back(std::make_unique<WallStressObserver>());
        all.push_back(std::make_unique<CheckpointObserver>(sc, sim, all, identity));
    }
    Observers(const Observers&) = delete;
    Observers& operator=(const Observers&) = delete;
};

/// What summary.json records of the run.
RunFacts run_facts(const scene::Scene& sc, const RunOptions& opt, Simulation& sim, const Observers& o,
                   const LoopResult& r) {
    const Diagnostics d = sim.diagnostics();
    RunFacts rs;
    rs.status = r.status;
    rs.failure = r.failure;
    rs.command_line = opt.command_line;
    rs.case_file = sc.source_file;
    rs.case_title = sc.title;
    rs.case_hash = sim.case_hash();
    rs.contact_law = sim.law_description();
    rs.effects = sim.effects().describe();
    rs.steps = sim.step_count();
    rs.threads = static_cast<std::uint64_t>(thread_count());
    rs.neighbour_rebuilds = sim.rebuild_count();
    rs.particle_sorts = sim.sort_count();
    rs.dt = sim.dt();
    rs.end_time = sc.time.end_time;
    rs.simulated_time = sim.time();
    rs.rayleigh_time = sim.time_scales().rayleigh_time;
    rs.contact_time = sim.time_scales().contact_time;
    rs.particles_present = sim.particle_count();
    rs.particles_inserted = sim.inserted_count();
    rs.fills = sim.fill_summaries();
    rs.particles_removed = sim.remover().removed_count();
    rs.particles_lost = sim.remover().lost_count();
    rs.max_overlap_ratio = std::max(o.series->max_overlap_seen(), d.max_overlap_ratio);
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
    rs.cg = !o.cg->output().empty();
    if (rs.cg) {
        rs.cg_samples = o.cg->output().samples();
        rs.cg_seconds = o.cg->output().seconds();
    }
    rs.stages = r.stages;
    rs.loop_seconds = r.wall;
    rs.setup_seconds = r.setup_seconds;
    rs.particle_steps = r.particle_steps;
    return rs;
}

/// summary.json over the "running" one (in place when the disk is full).
void write_summary(const std::string& path, const io::JsonObject& s, std::ostream& err) {
    try {
        io::write_json_file(path, s);
    } catch (const OutputError&) {
        try {
            io::overwrite_file_in_place(path, io::to_json(s));
        } catch (const OutputError& e) {
            err << "screwdem: summary.json not written: " << e.what() << "\n";
        }
    }
}

/// The run's last lines on the terminal.
void print_end(const scene::Scene& sc, const RunOptions& opt, const Simulation& sim, const LoopResult& r,
               const std::string& feed_line, std::ostream& out, std::ostream& err) {
    if (r.status != "failed") print_timing_table(r.stages, r.wall, out);
    out << r.status << ": " << sim.step_count() << " steps, t = " << sim.time() << " s, " << human_seconds(r.wall)
        << " wall, " << std::setprecision(3) << r.particle_steps / std::max(r.wall, 1e-9) << " particle-steps/s\n"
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
    if (r.output_failed)
        err << "screwdem: error: " << r.failure
            << "\n  run.h5 holds everything written before; free space, then continue "
            << "from the last checkpoint with --restart " << opt.out_dir << "\n";
    else if (r.status == "failed") err << "screwdem: simulation stopped: " << r.failure << "\n";
    else if (r.code != 0)
        err << "screwdem: " << r.status << " at t = " << sim.time()
            << " s; checkpoint written: continue with --restart " << opt.out_dir << " (exit code " << r.code << ")\n";
}

}  // namespace

int run_case(const scene::Scene& sc, const RunOptions& opt, std::ostream& out, std::ostream& err) {
    prepare_out_dir(opt, err);
    const std::string identity = case_identity(sc);
    // A restart reads the checkpoint first, so the simulation is set up without importing or
    // generating the particles it is about to replace; the particles are moved in, not copied.
    std::string ck;
    std::optional<io::Checkpoint> restart = read_restart(opt, identity, ck);
    const auto wall_start = std::chrono::steady_clock::now();
    if (!restart) check_memory(sc, opt.force);
    Simulation sim = restart ? Simulation(sc, opt.threads, *restart) : Simulation(sc, opt.threads);
    // From here on a stop (SIGINT, SIGTERM, the wall-time limit) is acted on by the stepping loop,
    // which writes the last state and a checkpoint; before, there is nothing a stop could lose.
    const stop::Deferred deferred_stops;
    if (sc.time.dt == 0) scene::check_output_intervals(sc.output, sim.dt(), "time.rayleigh_fraction");
    if (restart) {
        sim.restore(std::move(*restart));  // takes the particles; the observers' state stays in *restart
        out << "restarted from " << ck << " at t = " << sim.time() << " s (step " << sim.step_count() << ")\n";
        check_end_after_restart(sc, sim);
    }
    const std::uint64_t start_step = sim.step_count();
    const Observers obs(sc, sim, identity, err);
    if (restart)
        for (const auto& o : obs.all) o->load(*restart);  // CG windows, discharge, flow planes before it
    restart.reset();
    const bool resume = !opt.restart_dir.empty() && fs::exists(fs::path(opt.out_dir) / "run.h5") &&
                        fs::equivalent(fs::path(opt.out_dir), fs::path(opt.restart_dir));
    io::write_file_atomically((fs::path(opt.out_dir) / "case.toml").string(), sc.resolved_toml);
    const std::string summary_path = (fs::path(opt.out_dir) / "summary.json").string();
    const std::string start_date = iso8601_utc_now();
    write_running_summary(summary_path, sc);
    io::RunFile rf = open_run_file(opt, sim, *obs.series, resume);
    RunContext ctx{sc, sim, rf, opt.out_dir, total_steps_of(sc, sim.dt()), start_step > 0, resume};
    out << "screwdem run " << sc.source_file << " -> " << opt.out_dir << "\n"
        << "  " << sim.particle_count() << " particles, dt = " << sim.dt() << " s, " << ctx.total_steps << " steps, "
        << thread_count() << " thread(s), law: " << sim.law_description() << "\n"
        << "  effects: " << sim.effects().describe() << "\n"
        << std::flush;
    for (const std::string& w : feed_rate_window_warnings(sc, sim.particle_count())) err << w << "\n";
    for (const auto& o : obs.all) o->initialise(ctx);

    LoopResult r = run_steps(ctx, obs.all, opt, wall_start, out);
    finish_observers(ctx, obs.all, r);

    RunFacts rs = run_facts(sc, opt, sim, obs, r);
    rs.start_date = start_date;
    rs.first_step = start_step;
    if (start_step > 0) rs.restarted_from = ck;
    std::string feed_line;  // printed with the run's last lines
    const FeedRateFacts ff = obs.feed->summarize(sim, start_step > 0, err, feed_line);
    write_summary(summary_path, run_summary_json(rs, ff), err);
    print_end(sc, opt, sim, r, feed_line, out, err);
    return r.code;
}

}  // namespace screwdem::sim
