#include "screwdem/app/cli.hpp"

#include <unistd.h>

#include <CLI/CLI.hpp>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/core/stop.hpp"
#include "screwdem/geometry/mesh_command.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/parallel/communicator.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/accuracy_advice.hpp"
#include "screwdem/sim/build_info.hpp"
#include "screwdem/sim/distributed_simulation.hpp"
#include "screwdem/sim/feed_rate_recompute.hpp"
#include "screwdem/sim/memory_check.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/simulation.hpp"
#include "screwdem/sim/wall_time_estimate.hpp"
#include "screwdem/theory/theory_cli.hpp"

namespace screwdem::app {

namespace {

/// Splits "key=value" strings as given to --set.
std::vector<std::pair<std::string, std::string>> split_sets(const std::vector<std::string>& sets) {
    std::vector<std::pair<std::string, std::string>> out;
    for (const auto& s : sets) {
        const auto eq = s.find('=');
        if (eq == std::string::npos || eq == 0)
            throw InputError({"--set"}, s, "expected key=value, got '" + s + "'", "write e.g. --set time.end_time=0.5");
        out.emplace_back(s.substr(0, eq), s.substr(eq + 1));
    }
    return out;
}

/// argv as one shell-quoted line (for summary.json).
std::string command_line(int argc, char** argv) {
    std::string line;
    for (int i = 0; i < argc; ++i) {
        const std::string a = argv[i];
        if (i) line += ' ';
        if (!a.empty() && a.find_first_not_of("abcdefghijklmnopqrstuvwxyzABCDEFGHIJKLMNOPQRSTUVWXYZ0123456789_-+=./,:@%") ==
                              std::string::npos) {
            line += a;
        } else {
            line += '\'';
            for (char c : a) line += c == '\'' ? std::string("'\\''") : std::string(1, c);
            line += '\'';
        }
    }
    return line;
}

std::string default_out_dir(const std::string& case_path) {
    return (std::filesystem::path("runs") / std::filesystem::path(case_path).stem()).string();
}

/// "5%" or "0.05" as a relative error in (0, 1); empty: none asked for.
std::optional<double> parse_target_error(const std::string& text) {
    if (text.empty()) return std::nullopt;
    std::string t = text;
    const bool pct = !t.empty() && t.back() == '%';
    if (pct) t.pop_back();
    char* end = nullptr;
    double v = std::strtod(t.c_str(), &end);
    if (t.empty() || *end != '\0' || !std::isfinite(v))
        throw InputError({"command line"}, "--target-error", "'" + text + "' is not a number", "write e.g. 5% or 0.05");
    if (pct) v /= 100.0;
    if (!(v > 0.0 && v < 1.0))
        throw InputError({"command line"}, "--target-error",
                         "'" + text + "' is not a relative error between 0 and 100 %", "write e.g. 5% or 0.05");
    return v;
}

/// Every option of every subcommand: CLI11 writes the parsed values here.
struct Arguments {
    std::string case_path, out_dir, restart_dir;
    std::vector<std::string> sets;
    int threads = 0;
    bool quiet = false;
    double max_wall = 0.0;
    std::uint64_t thermo_every = 0;
    bool overwrite = false, force = false;
    bool no_estimate = false;
    double max_trial_seconds = sim::EstimateOptions{}.max_trial_seconds;
    std::string target_error_text;
    std::string part, out_file;
    std::string run_dir, json_out;
    std::string which;
};

/// The subcommands, in the order `screwdem --help` lists them.
struct Subcommands {
    CLI::App* run = nullptr;
    CLI::App* check = nullptr;
    CLI::App* mesh = nullptr;
    CLI::App* summarize = nullptr;
    CLI::App* theory = nullptr;
};

CLI::App* add_run(CLI::App& cli, Arguments& a) {
    auto* run = cli.add_subcommand("run", "Run a case file: screwdem run CASE.toml [--set k=v]... [--out DIR]");
    run->add_option("case", a.case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
    run->add_option("--set", a.sets, "override a case key: --set time.end_time=0.5 (repeatable)");
    run->add_option("--out", a.out_dir, "output folder (default runs/<case name>)");
    run->add_option("--threads", a.threads, "OpenMP threads (default: 1 below 5000 particles, else all cores)")
        ->check(CLI::NonNegativeNumber);
    run->add_option("--restart", a.restart_dir, "continue from the newest checkpoint in this output folder")
        ->check(CLI::ExistingDirectory);
    run->add_option("--max-wall-seconds", a.max_wall,
                    "stop cleanly with a checkpoint after this wall time (counted from the start; exit code 75)")
        ->check(CLI::NonNegativeNumber);
    run->add_flag("--quiet", a.quiet, "no thermo lines while running (the start lines and the final report stay)");
    run->add_option("--thermo", a.thermo_every,
                    "a thermo line (step, t, particles, KE, contacts, max overlap/R, psps, ETA) every N steps "
                    "(default 0: every output.log_interval seconds of wall time, 5 s)")
        ->check(CLI::NonNegativeNumber);
    run->add_flag("--force", a.force, "run even when the memory estimate exceeds the available memory");
    run->add_flag("--overwrite", a.overwrite,
                  "replace a previous run in the --out folder (its run.h5, summary.json and checkpoints are removed)");
    return run;
}

CLI::App* add_check(CLI::App& cli, Arguments& a) {
    auto* check = cli.add_subcommand(
        "check", "Validate a case, print derived quantities and estimate the wall time of its run (short timed trial)");
    check->add_option("case", a.case_path, "case file (TOML)")->required()->check(CLI::ExistingFile);
    check->add_option("--set", a.sets, "override a case key (repeatable)");
    check->add_option("--threads", a.threads, "threads the run would use, for the wall-time estimate (default as run)")
        ->check(CLI::NonNegativeNumber);
    check->add_flag("--force", a.force, "set the case up even when the memory estimate exceeds the available memory");
    check->add_flag("--no-estimate", a.no_estimate, "skip the wall-time estimate (its calibration takes a few seconds)");
    check
        ->add_option("--max-trial-seconds", a.max_trial_seconds,
                     "most CPU seconds of the estimate's trial (it stops once the case has developed; default 60)")
        ->check(CLI::PositiveNumber);
    check->add_option("--target-error", a.target_error_text,
                      "relative error to stay within, e.g. 5% or 0.05: names the cheapest measured setting of each knob "
                      "(time step, Young's modulus, skin, CG width) that keeps it (docs/accuracy-cost.md)");
    return check;
}

/// mesh, summarize and theory: the subcommands that need no case file.
void add_tools(CLI::App& cli, Arguments& a, Subcommands& sub) {
    auto* mesh = cli.add_subcommand("mesh",
                                    "Generate a wall mesh: screwdem mesh screw|barrel|hopper [--set k=v]... --out FILE");
    mesh->add_option("part", a.part, "screw, barrel or hopper")
        ->required()
        ->check(CLI::IsMember({"screw", "barrel", "hopper"}));
    mesh->add_option("--set", a.sets, "generator parameter key=value in SI units (repeatable)");
    mesh->add_option("--out", a.out_file, "output file (.stl, .off, .obj, .ply)")->required();
    mesh->footer("`screwdem mesh screw|barrel|hopper --help` lists that part's parameters with unit and default.");
    sub.mesh = mesh;

    auto* summarize = cli.add_subcommand(
        "summarize",
        "Recompute the feed-rate statistics of a finished run from its folder: screwdem summarize RUN_DIR [--json FILE]");
    summarize->add_option("run_dir", a.run_dir, "output folder of a run (run.h5, case.toml)")
        ->required()
        ->check(CLI::ExistingDirectory);
    summarize->add_option("--json", a.json_out, "also write the feed_rate group (as in summary.json) to this file");
    sub.summarize = summarize;

    auto* theory = cli.add_subcommand(
        "theory",
        "Continuum theory: screwdem theory plug-flow|couette|couette-unsteady|plane-shear|janssen-fit|screw [--set k=v]... [--out FILE.csv]");
    theory->add_option("model", a.which, "plug-flow, couette, couette-unsteady, plane-shear, janssen-fit or screw")
        ->required();
    theory->add_option("--set", a.sets, "model parameter key=value in SI units (repeatable)");
    theory->add_option("--out", a.out_file, "write the profiles as CSV");
    sub.theory = theory;
}

/// `screwdem check`: the report, the accuracy advice and (unless --no-estimate) the wall-time estimate.
int run_check(const scene::Scene& sc, const Arguments& a) {
    const std::optional<double> target_error = parse_target_error(a.target_error_text);
    sim::check_memory(sc, a.force);
    // One set-up for the report and the trial runs of the estimate.
    sim::Simulation simulation(sc, a.threads);
    sim::check_case(simulation, sc, std::cout);
    sim::print_accuracy_advice(sim::measured_accuracy_table(), sim::case_knob_values(simulation, sc), target_error,
                               std::cout, a.case_path);
    if (!a.no_estimate) {
        sim::EstimateOptions eo;
        eo.threads = a.threads;
        eo.max_trial_seconds = a.max_trial_seconds;
        sim::print_wall_time_estimate(sim::estimate_wall_time(simulation, sc, eo), std::cout);
    }
    return 0;
}

/// `screwdem run`: one rank, or the decomposed run when mpirun started several.
int run_run(const scene::Scene& sc, const Arguments& a, int argc, char** argv) {
    sim::RunOptions opt;
    opt.out_dir = a.out_dir.empty() ? (a.restart_dir.empty() ? default_out_dir(a.case_path) : a.restart_dir) : a.out_dir;
    opt.threads = a.threads;
    opt.restart_dir = a.restart_dir;
    opt.quiet = a.quiet;
    opt.thermo_every = a.thermo_every;
    opt.command_line = command_line(argc, argv);
    opt.max_wall_seconds = a.max_wall;
    opt.overwrite = a.overwrite;
    opt.force = a.force;
    // mpirun -np N with a build without MPI would run N copies of the whole case into one folder.
    if (!parallel::mpi_built() && parallel::launched_size() > 1)
        throw InputError(
            {}, "mpirun",
            "this screwdem was built without MPI (SCREWDEM_MPI=OFF), so mpirun would start " +
                std::to_string(parallel::launched_size()) + " copies of the whole run",
            "run it without mpirun, or rebuild with libopenmpi-dev installed (tools/setup; cmake -DSCREWDEM_MPI=ON)");
    // Started by mpirun with several ranks: the decomposed run (docs/parallel.md).
    if (parallel::Communicator& comm = parallel::world(); comm.size() > 1)
        return sim::run_case_distributed(sc, opt, comm, std::cout, std::cerr);
    const int code = sim::run_case(sc, opt, std::cout, std::cerr);
    if (io::RunFile::abandoned_any()) {
        // run.h5 was given up after a failed write: the HDF5 exit handler would try to flush
        // it into the full disk again (it crashed doing so), so the process ends here.
        std::cout.flush();
        std::cerr.flush();
        std::fflush(nullptr);
        std::_Exit(code);
    }
    return code;
}

/// The parsed command: its exit code (0 done, 1 simulation failed, 2 input error).
int dispatch(const Subcommands& sub, const Arguments& a, int argc, char** argv) {
    try {
        if (*sub.mesh) return geometry::run_mesh_command(a.part, split_sets(a.sets), a.out_file, std::cout, std::cerr);
        if (*sub.theory)
            return theory::run_theory_command(a.which, split_sets(a.sets), a.out_file, std::cout, std::cerr);
        if (*sub.summarize) return sim::run_summarize_command(a.run_dir, a.json_out, std::cout);
        const scene::Scene sc = scene::load_case(a.case_path, a.sets);
        if (*sub.check) return run_check(sc, a);
        return run_run(sc, a, argc, argv);
    } catch (const InputError& e) {
        // On several ranks every rank finds the same error: rank 0 reports it.
        if (!parallel::launched_by_mpi() || parallel::world().rank() == 0) std::cerr << e.what() << "\n";
        return 2;
    } catch (const SimulationError& e) {
        std::cerr << "screwdem: simulation stopped: " << e.what() << "\n";
        return 1;
    } catch (const std::exception& e) {
        std::cerr << "screwdem: error: " << e.what() << "\n";
        if (io::RunFile::abandoned_any()) {  // as above: no HDF5 exit handler after a failed write
            std::cerr.flush();
            std::fflush(nullptr);
            std::_Exit(1);
        }
        return 1;
    }
}

}  // namespace

int main(int argc, char** argv) {
    CLI::App cli{
        "screwdem — discrete element simulation of hopper-coupled screw feeders.\n"
        "All quantities in SI units. Documentation: docs/ (case-format.md, output.md, physics.md)."};
    cli.require_subcommand(1);
    cli.footer(
        "Exit codes: 0 done, 1 the simulation failed (NaN, runaway overlap, disk full), 2 input error, "
        "75 stopped by --max-wall-seconds, 130 SIGINT (Ctrl-C), 143 SIGTERM; a run stopped by 75, 130 or "
        "143 has written a checkpoint (continue with --restart). See docs/output.md.");
    const sim::BuildInfo& build = sim::build_info();
    cli.set_version_flag("--version", "screwdem " + build.version + " (commit " + build.commit +
                                          (build.dirty == "yes" ? ", modified" : "") + ", " + build.build_type + ")");

    Arguments a;
    Subcommands sub;
    sub.run = add_run(cli, a);
    sub.check = add_check(cli, a);
    add_tools(cli, a, sub);
    try {
        cli.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        // `screwdem mesh PART --help`: the part's parameter table (the one --set is checked against).
        if (sub.mesh->parsed() && !a.part.empty()) {
            std::cout << sub.mesh->help() << "\n" << geometry::mesh_parameter_help(a.part);
            return 0;
        }
        return cli.exit(e) == 0 ? 0 : 2;
    } catch (const CLI::ParseError& e) {
        return cli.exit(e) == 0 ? 0 : 2;
    }

    // Ctrl-C, SIGTERM and the wall-time limit end set-up at once and make a run stop with a
    // checkpoint (screwdem/core/stop.hpp; exit codes 130, 143, 75 in docs/output.md).
    stop::install(*sub.run ? a.max_wall : 0.0);
    return dispatch(sub, a, argc, argv);
}

}  // namespace screwdem::app
