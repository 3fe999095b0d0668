// `screwdem run` on several MPI ranks: the step loop of DistributedSimulation, thermo lines and
// summary.json written by rank 0.
#include <chrono>
#include <cmath>
#include <filesystem>
#include <iomanip>

#include "screwdem/core/error.hpp"
#include "screwdem/io/atomic_file.hpp"
#include "screwdem/io/json.hpp"
#include "screwdem/sim/build_info.hpp"
#include "screwdem/sim/distributed_simulation.hpp"
#include "run_loop.hpp"

namespace screwdem::sim {

namespace fs = std::filesystem;

namespace {

io::JsonObject diagnostics_json(const DistributedDiagnostics& g, const std::vector<std::string>& mesh_names) {
    io::JsonObject o;
    o.set("particles", g.particles);
    o.set("kinetic_energy", g.kinetic_energy);
    o.set("rotational_energy", g.rotational_energy);
    o.set("contacts", g.contacts);
    o.set("wall_contacts", g.wall_contacts);
    o.set("contacts_per_particle",
          g.particles > 0 ? 2.0 * static_cast<double>(g.contacts - g.wall_contacts) / static_cast<double>(g.particles)
                          : 0.0);
    o.set("max_overlap_ratio", g.max_overlap_ratio);
    o.set("momentum", std::vector<double>{g.momentum.x, g.momentum.y, g.momentum.z});
    if (!g.mesh_loads.empty()) {
        // Force [N] and torque about the mesh's axis point [N m] of the last step, summed over ranks.
        io::JsonObject meshes;
        for (std::size_t m = 0; m < g.mesh_loads.size() && m < mesh_names.size(); ++m) {
            io::JsonObject l;
            const auto& [f, t] = g.mesh_loads[m];
            l.set("force", std::vector<double>{f.x, f.y, f.z});
            l.set("torque", std::vector<double>{t.x, t.y, t.z});
            meshes.set(mesh_names[m], l);
        }
        o.set("mesh_loads", meshes);
    }
    return o;
}

/// The run options and case features that a run on several ranks refuses (InputError, the same
/// on every rank), and an output folder that already holds a run without --overwrite.
void check_distributed_run(const scene::Scene& sc, const RunOptions& opt, const fs::path& summary_path) {
    const std::string fix = "run with 1 rank (docs/parallel.md)";
    if (!opt.restart_dir.empty())
        throw InputError({opt.restart_dir}, "--restart", "restarts are not supported with several MPI ranks yet", fix);
    if (opt.max_wall_seconds > 0)
        throw InputError({}, "--max-wall-seconds",
                         "a wall-time limit (it stops with a checkpoint) is not supported with several MPI ranks yet",
                         fix);
    check_distributed_support(sc);
    if (fs::exists(summary_path) && !opt.overwrite)
        throw InputError({opt.out_dir}, "--out", "the output folder already holds a run (summary.json)",
                         "choose another --out, or add --overwrite to replace it");
}

/// The opening lines of rank 0: ranks, threads, particles, dt, steps, law, the rank grid and its cuts.
void print_run_header(std::ostream& out, const scene::Scene& sc, const DistributedSimulation& sim,
                      const parallel::Communicator& comm, const DistributedDiagnostics& first, std::uint64_t steps,
                      bool quiet) {
    out << "screwdem: " << sc.source_file << " on " << comm.describe() << ", " << sim.threads()
        << " OpenMP thread(s) per rank\n"
        << "  " << first.particles << " particles, dt " << sim.dt() << " s, " << steps << " steps, law "
        << sim.law_description() << "\n  rank grid " << sim.grid().dims()[0] << " x " << sim.grid().dims()[1] << " x "
        << sim.grid().dims()[2];
    for (int a = 0; a < 3; ++a) {
        if (sim.grid().axis[static_cast<std::size_t>(a)].count() < 2) continue;
        out << ", cuts along "
            << "xyz"[a];
        for (const double c : sim.grid().axis[static_cast<std::size_t>(a)].cut) out << ' ' << c;
        out << " m";
    }
    out << "; no run.h5 on several ranks (summary.json only)\n";
    if (!quiet) out << "  step        time [s]     particles  KE [J]        contacts  ghosts  imbalance\n";
}

/// Traffic over the loop (summed over ranks), per step: the scaling model's input.
io::JsonObject traffic_json(const DistributedDiagnostics& last, int ranks) {
    const Traffic& t = last.traffic;
    const double n = t.steps > 0 ? static_cast<double>(t.steps) : 1.0;
    io::JsonObject tr;
    tr.set("steps", t.steps);
    tr.set("rebuilds", t.rebuilds);
    tr.set("halo_bytes_per_step", static_cast<double>(t.halo_bytes) / n);
    tr.set("halo_messages_per_step", static_cast<double>(t.halo_messages) / n);
    tr.set("rebuild_bytes_per_step", static_cast<double>(t.rebuild_bytes) / n);
    tr.set("rebuild_messages_per_step", static_cast<double>(t.rebuild_messages) / n);
    tr.set("ghosts_per_rank", static_cast<double>(last.ghosts) / ranks);
    tr.set("note",
           "bytes and messages sent to other ranks, summed over the ranks; the per-step rebuild vote is "
           "one collective (MPI reductions and count exchanges are not in the bytes)");
    return tr;
}

/// The parallel group of summary.json: communicator, ranks, threads, grid and cuts, rebuilds,
/// migration, ghosts, balance and traffic.
io::JsonObject parallel_json(const DistributedSimulation& sim, const parallel::Communicator& comm,
                             const DistributedDiagnostics& last) {
    io::JsonObject par;
    par.set("communicator", comm.describe());
    par.set("ranks", comm.size());
    par.set("threads_per_rank", sim.threads());
    par.set("grid",
            std::vector<double>{static_cast<double>(sim.grid().dims()[0]), static_cast<double>(sim.grid().dims()[1]),
                                static_cast<double>(sim.grid().dims()[2])});
    io::JsonObject cuts;  // the cut positions of each divided axis [m]
    for (int a = 0; a < 3; ++a)
        if (sim.grid().axis[static_cast<std::size_t>(a)].count() > 1)
            cuts.set(std::string(1, "xyz"[a]), sim.grid().axis[static_cast<std::size_t>(a)].cut);
    par.set("cuts", cuts);
    par.set("rebuilds", static_cast<std::uint64_t>(sim.rebuild_count()));
    par.set("migrated", last.migrated);
    par.set("ghosts", last.ghosts);
    par.set("imbalance", last.imbalance);
    par.set("traffic", traffic_json(last, comm.size()));
    return par;
}

/// Wall and CPU seconds of a distributed run [s].
struct RunTimes {
    double setup = 0.0, loop = 0.0;                                    ///< wall seconds of the set-up and of the loop
    double loop_cpu_rank0 = 0.0, loop_cpu_all = 0.0, cpu_total = 0.0;  ///< CPU seconds
};

/// summary.json of a distributed run (rank 0).
io::JsonObject distributed_summary_json(const scene::Scene& sc, const RunOptions& opt, const DistributedSimulation& sim,
                                        const parallel::Communicator& comm, const DistributedDiagnostics& first,
                                        const DistributedDiagnostics& last, const RunTimes& times) {
    io::JsonObject s;
    const BuildInfo& b = build_info();
    io::JsonObject program;
    program.set("version", b.version);
    program.set("commit", b.commit);
    program.set("command_line", opt.command_line);
    s.set("program", program);
    s.set("case", sc.source_file);
    s.set("finished", iso8601_utc_now());
    s.set("parallel", parallel_json(sim, comm, last));
    s.set("steps", sim.step_count());
    s.set("time", sim.time());
    s.set("dt", sim.dt());
    s.set("start", diagnostics_json(first, sim.mesh_names()));
    s.set("end", diagnostics_json(last, sim.mesh_names()));
    io::JsonObject timing;
    timing.set("setup_wall_seconds", times.setup);
    timing.set("loop_wall_seconds", times.loop);
    timing.set("loop_cpu_seconds_rank0", times.loop_cpu_rank0);
    timing.set("loop_cpu_seconds_all_ranks", times.loop_cpu_all);
    timing.set("cpu_seconds_total", times.cpu_total);
    s.set("timing", timing);
    return s;
}

}  // namespace

int run_case_distributed(const scene::Scene& sc, const RunOptions& opt, parallel::Communicator& comm, std::ostream& out,
                         std::ostream& err) {
    const fs::path summary_path = fs::path(opt.out_dir) / "summary.json";
    check_distributed_run(sc, opt, summary_path);
    const bool root = comm.rank() == 0;
    try {
        const auto wall_start = std::chrono::steady_clock::now();
        const double cpu_start = process_cpu_seconds();
        DistributedOptions dopt;
        dopt.threads = opt.threads > 0 ? opt.threads : 1;  // ranks fill the cores; threads only when asked
        DistributedSimulation sim(sc, comm, dopt);
        RunTimes times;
        times.setup = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_start).count();
        const auto steps = static_cast<std::uint64_t>(std::llround(sc.time.end_time / sim.dt()));
        const std::uint64_t every = opt.thermo_every > 0 ? opt.thermo_every : std::max<std::uint64_t>(1, steps / 10);
        const DistributedDiagnostics first = sim.diagnostics();
        if (root) print_run_header(out, sc, sim, comm, first, steps, opt.quiet);
        auto thermo = [&](const DistributedDiagnostics& g) {
            if (!root || opt.quiet) return;
            out << "  " << std::setw(10) << sim.step_count() << "  " << std::setw(11) << sim.time() << "  "
                << std::setw(9) << g.particles << "  " << std::setw(12) << g.kinetic_energy << "  " << std::setw(8)
                << g.contacts << "  " << std::setw(6) << g.ghosts << "  " << std::setw(5) << std::setprecision(3)
                << g.imbalance << std::setprecision(6) << "\n"
                << std::flush;
        };
        thermo(first);
        const auto loop_start = std::chrono::steady_clock::now();
        const double loop_cpu_start = process_cpu_seconds();
        while (sim.step_count() < steps) {
            sim.step();
            if (sim.step_count() % every == 0 && sim.step_count() < steps) thermo(sim.diagnostics());
        }
        times.loop = std::chrono::duration<double>(std::chrono::steady_clock::now() - loop_start).count();
        std::vector<double> cpu{process_cpu_seconds() - loop_cpu_start};
        times.loop_cpu_rank0 = cpu[0];
        comm.sum(std::span<double>(cpu));
        times.loop_cpu_all = cpu[0];
        const DistributedDiagnostics last = sim.diagnostics();
        thermo(last);
        if (root) {
            times.cpu_total = process_cpu_seconds() - cpu_start;
            const io::JsonObject s = distributed_summary_json(sc, opt, sim, comm, first, last, times);
            fs::create_directories(opt.out_dir);
            io::write_file_atomically(summary_path.string(), io::to_json(s));
            out << "done: " << sim.step_count() << " steps, " << last.particles << " particles, " << last.contacts
                << " contacts, " << times.loop << " s wall in the loop; " << summary_path.string() << "\n";
        }
        return 0;
    } catch (const InputError&) {
        throw;  // from the set-up: the same on every rank
    } catch (const std::exception& e) {
        // One rank failed (NaN, runaway overlap, a failed write): the others would wait for it.
        err << "screwdem: simulation stopped on rank " << comm.rank() << ": " << e.what() << "\n";
        comm.abort(1);
    }
    return 1;  // not reached: abort() ends the process
}

}  // namespace screwdem::sim
