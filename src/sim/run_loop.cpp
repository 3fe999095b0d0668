#include "run_loop.hpp"

#include <algorithm>
#include <csignal>
#include <time.h>

#include "screwdem/core/error.hpp"
#include "screwdem/core/stop.hpp"
#include "screwdem/sim/terminal_report.hpp"
#include "screwdem/sim/wall_time_estimate.hpp"

namespace screwdem::sim {

double process_cpu_seconds() {
    timespec ts{};
    clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &ts);
    return static_cast<double>(ts.tv_sec) + 1e-9 * static_cast<double>(ts.tv_nsec);
}

namespace {

/// Thermo lines (docs/output.md, "Terminal") and the ETA they print: every opt.thermo_every
/// steps, else every output.log_interval seconds of wall time; none with --quiet.
class Progress {
public:
    Progress(const RunContext& ctx, const RunOptions& opt, std::ostream& out)
        : ctx_(ctx),
          opt_(opt),
          out_(out),
          start_step_(ctx.sim.step_count()),
          eta_(particle_count_model(ctx.scene, 0.0), ctx.sim.dt(), static_cast<double>(ctx.total_steps) * ctx.sim.dt()),
          cpu0_(process_cpu_seconds()) {}
    /// A thermo line for the state at `wall` seconds into the loop.
    void line(double wall, double particle_steps) {
        const Simulation& sim = ctx_.sim;
        const double frac = static_cast<double>(sim.step_count() - start_step_) /
                            std::max<double>(1.0, static_cast<double>(ctx_.total_steps - start_step_));
        eta_.record({.wall = wall,
                     .cpu = process_cpu_seconds() - cpu0_,
                     .t = sim.time(),
                     .particles = static_cast<double>(sim.particle_count()),
                     .inserted = static_cast<double>(sim.inserted_count()),
                     .removed = static_cast<double>(sim.remover().removed_count() + sim.remover().lost_count()),
                     .particle_steps = particle_steps,
                     .steps = static_cast<double>(sim.step_count() - start_step_)});
        last_step_ = sim.step_count();
        if (opt_.quiet) return;
        out_ << thermo_line(thermo_row(sim, particle_steps / std::max(wall, 1e-9), frac, eta_.remaining())) << "\n"
             << std::flush;
    }
    /// True when the current step had its line.
    bool printed_now() const { return last_step_ == ctx_.sim.step_count(); }

private:
    const RunContext& ctx_;
    const RunOptions& opt_;
    std::ostream& out_;
    std::uint64_t start_step_;
    EtaEstimate eta_;
    double cpu0_;
    std::uint64_t last_step_ = ~std::uint64_t{0};
};

/// The observers after a step, then the thermo line and the wall-time limit; false to stop.
bool after_step(RunContext& ctx, const std::vector<std::unique_ptr<Observer>>& observers, const RunOptions& opt,
                Progress& progress, LoopResult& r, std::chrono::steady_clock::time_point wall_start,
                std::chrono::steady_clock::time_point wall0, std::chrono::steady_clock::time_point& last_log) {
    StageClock lap;
    observers.front()->sample(ctx);
    r.stages.cg += lap.lap();
    r.particle_steps += static_cast<double>(ctx.sim.particle_count());
    for (std::size_t k = 1; k < observers.size(); ++k) observers[k]->sample(ctx);
    const std::uint64_t step = ctx.sim.step_count();
    if (opt.thermo_every > 0 && step % opt.thermo_every == 0)
        progress.line(std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count(), r.particle_steps);
    if ((step & 63) == 0) {
        const auto now = std::chrono::steady_clock::now();
        if (opt.max_wall_seconds > 0 && std::chrono::duration<double>(now - wall_start).count() > opt.max_wall_seconds) {
            r.status = stop::reason(SIGALRM);
            r.code = stop::exit_wall_time;
            return false;
        }
        const double log_every = ctx.scene.output.log_interval > 0 ? ctx.scene.output.log_interval : 5.0;
        if (opt.thermo_every == 0 && std::chrono::duration<double>(now - last_log).count() >= log_every) {
            last_log = now;
            progress.line(std::chrono::duration<double>(now - wall0).count(), r.particle_steps);
        }
    }
    r.stages.output += lap.lap();
    return true;
}

/// An error that ends the loop as failed.
void fail(LoopResult& r, const std::exception& e, bool output) {
    r.status = "failed";
    r.failure = e.what();
    r.output_failed = r.output_failed || output;
    r.code = 1;
}

}  // namespace

LoopResult run_steps(RunContext& ctx, const std::vector<std::unique_ptr<Observer>>& observers, const RunOptions& opt,
                     std::chrono::steady_clock::time_point wall_start, std::ostream& out) {
    LoopResult r;
    Simulation& sim = ctx.sim;
    const auto wall0 = std::chrono::steady_clock::now();
    r.setup_seconds = std::chrono::duration<double>(wall0 - wall_start).count();
    auto last_log = wall0;
    const StageTimes at_start = sim.stage_times();  // the simulation's stages from here on
    Progress progress(ctx, opt, out);
    if (!opt.quiet) out << thermo_header() << "\n";
    progress.line(0.0, 0.0);
    try {
        while (sim.step_count() < ctx.total_steps) {
            if (const int sig = stop::requested) {
                r.status = stop::reason(sig);
                r.code = stop::exit_code(sig);
                break;
            }
            for (const auto& o : observers) o->prepare(ctx);
            sim.step();
            if (!after_step(ctx, observers, opt, progress, r, wall_start, wall0, last_log)) break;
        }
    } catch (const SimulationError& e) {
        fail(r, e, false);
    } catch (const OutputError& e) {
        // Disk full (or similar) while writing run.h5 or a checkpoint: run.h5 keeps everything up
        // to its last completed append, and --restart continues from the last checkpoint written
        // before the failure; nothing more is written to the files that failed.
        fail(r, e, true);
    }
    r.wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - wall0).count();
    const StageTimes now = sim.stage_times();
    r.stages.pair_forces = now.pair_forces - at_start.pair_forces;
    r.stages.walls = now.walls - at_start.walls;
    r.stages.neighbour = now.neighbour - at_start.neighbour;
    r.stages.integration = now.integration - at_start.integration;
    r.stages.insertion_outlet = now.insertion_outlet - at_start.insertion_outlet;
    // The last state, as LIGGGHTS' last thermo line (unless the step grid just printed it).
    if (!opt.quiet && r.status != "failed" && !progress.printed_now()) progress.line(r.wall, r.particle_steps);
    return r;
}

void finish_observers(RunContext& ctx, const std::vector<std::unique_ptr<Observer>>& observers, LoopResult& r) {
    // Last state: always written, also after a failure (the snapshot shows what went wrong); a
    // stop on request also writes a checkpoint, from which --restart continues.
    const bool failed = r.status == "failed";
    try {
        if (!r.output_failed)
            for (const auto& o : observers) o->finish(ctx, failed);
        if (!r.output_failed) ctx.file.close();
    } catch (const OutputError& e) {
        fail(r, e, true);
    }
    if (r.output_failed) ctx.file.abandon();
}

}  // namespace screwdem::sim
