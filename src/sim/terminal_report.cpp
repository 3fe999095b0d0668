#include "screwdem/sim/terminal_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <iomanip>
#include <sstream>

#include "screwdem/sim/simulation.hpp"

namespace screwdem::sim {

ThermoRow thermo_row(const Simulation& sim, double psps, double done, double eta) {
    const Diagnostics d = sim.diagnostics();
    ThermoRow r;
    r.step = sim.step_count();
    r.time = sim.time();
    r.particles = sim.particle_count();
    r.kinetic_energy = d.kinetic_energy + d.rotational_energy;
    r.contacts = d.contacts;
    r.max_overlap_ratio = d.max_overlap_ratio;
    r.particle_steps_per_second = psps;
    r.done = done;
    r.eta_seconds = eta;
    return r;
}

namespace {

std::string eta_text(double t) {
    if (!std::isfinite(t)) return "?";
    char b[32];
    // No spaces: every thermo column is one word, so the lines split into columns.
    if (t < 120) std::snprintf(b, sizeof b, "%.0fs", t);
    else if (t < 7200) std::snprintf(b, sizeof b, "%.1fmin", t / 60);
    else std::snprintf(b, sizeof b, "%.1fh", t / 3600);
    return b;
}

}  // namespace

std::string thermo_header() {
    char b[200];
    std::snprintf(b, sizeof b, "%12s %12s %9s %12s %9s %11s %10s %6s %9s", "Step", "Time[s]", "Particles", "KinEng[J]",
                  "Contacts", "MaxOvl/R[-]", "psps[1/s]", "Done%", "ETA");
    return b;
}

std::string thermo_line(const ThermoRow& r) {
    char b[200];
    std::snprintf(b, sizeof b, "%12llu %12.6g %9llu %12.5e %9llu %11.4e %10.3e %6.1f %9s",
                  static_cast<unsigned long long>(r.step), r.time, static_cast<unsigned long long>(r.particles),
                  r.kinetic_energy, static_cast<unsigned long long>(r.contacts), r.max_overlap_ratio,
                  r.particle_steps_per_second, 100.0 * r.done, eta_text(r.eta_seconds).c_str());
    return b;
}

EtaEstimate::EtaEstimate(ParticleCountModel model, double dt, double end_time)
    : model_(std::move(model)), dt_(dt), end_time_(end_time) {}

void EtaEstimate::record(const Progress& p) {
    // Keep records at least 0.1 s of wall time apart, and only those of the later half of the
    // elapsed wall time (plus the one just before it): the cost and removal rate are measured there.
    if (!records_.empty() && p.wall - records_.back().wall < 0.1) records_.back() = p;
    else records_.push_back(p);
    while (records_.size() > 2 && records_[1].wall <= 0.5 * p.wall) records_.pop_front();
}

double EtaEstimate::remaining() const {
    if (records_.size() < 2) return std::nan("");
    const Progress& a = records_.front();
    const Progress& b = records_.back();
    // Cost in CPU time over the recent window, wall/CPU of the whole loop (1 without a CPU clock).
    const bool cpu = b.cpu > a.cpu && b.cpu > 0.0;
    const double dcost = cpu ? b.cpu - a.cpu : b.wall - a.wall;
    const double wall_per_cost = cpu ? b.wall / b.cpu : 1.0;
    if (!(dcost > 0.0) || !(b.t > a.t)) return std::nan("");
    const double T = end_time_;
    if (b.t >= T) return 0.0;
    const double removal_rate = std::max(0.0, (b.removed - a.removed) / (b.t - a.t));
    // Share of the nominal insertions of the recent window that got in (a full hopper takes fewer);
    // 1 when none were due.
    const double nominal = model_.count_at(b.t) - model_.count_at(a.t);
    const double share = nominal > 0.0 ? std::clamp((b.inserted - a.inserted) / nominal, 0.0, 1.0) : 1.0;
    const double n_now = model_.count_at(b.t);
    const double remaining_steps = std::max(0.0, std::round((T - b.t) / dt_));
    // Mean N over (t_now, T]: midpoints of 200 parts (N is piecewise linear between kinks).
    const int parts = 200;
    double n_sum = 0.0;
    for (int k = 0; k < parts; ++k) {
        const double t = b.t + (k + 0.5) * (T - b.t) / parts;
        n_sum += std::max(0.0, b.particles + share * (model_.count_at(t) - n_now) - removal_rate * (t - b.t));
    }
    const double remaining_particle_steps = n_sum / parts * remaining_steps;
    const double dps = b.particle_steps - a.particle_steps;
    if (dps > 0.0 && remaining_particle_steps > 0.0) return dcost / dps * remaining_particle_steps * wall_per_cost;
    const double dsteps = b.steps - a.steps;  // no particles: the fixed cost of a step (meshes, insertion)
    return dsteps > 0.0 ? dcost / dsteps * remaining_steps * wall_per_cost : std::nan("");
}

void print_timing_table(const StageTimes& stages, double loop, std::ostream& out) {
    static const char* titles[][2] = {{"pair_forces", "pair forces (+ box walls)"},
                                      {"walls", "mesh walls"},
                                      {"neighbour", "neighbour search + rebuild"},
                                      {"integration", "integration"},
                                      {"insertion_outlet", "insertion + outlet"},
                                      {"output", "output"},
                                      {"cg", "coarse-graining"},
                                      {"other", "other"}};
    char b[160];
    out << "timing breakdown of the stepping loop:\n";
    std::snprintf(b, sizeof b, "  %-28s %10s %8s\n", "stage", "time [s]", "%total");
    out << b;
    for (const StageRow& r : stage_rows(stages, loop)) {
        const char* title = r.name.c_str();
        for (const auto& t : titles)
            if (r.name == t[0]) title = t[1];
        std::snprintf(b, sizeof b, "  %-28s %10.3f %8.2f\n", title, r.seconds, loop > 0 ? 100.0 * r.seconds / loop : 0.0);
        out << b;
    }
    std::snprintf(b, sizeof b, "  %-28s %10.3f %8.2f\n", "total", loop, loop > 0 ? 100.0 : 0.0);
    out << b;
}

std::string feed_rate_line(const measure::FeedRateSummary& fr) {
    std::ostringstream line;
    const bool window = fr.end_time > fr.start_time;
    line << std::setprecision(4) << "feed rate ";
    if (window) line << fr.mean_rate << " kg/s";
    else line << "undefined (empty window)";
    if (std::isfinite(fr.mean_interval.half_width) && fr.mean_interval.samples >= 2)
        line << " +- " << std::setprecision(2) << fr.mean_interval.half_width << " (" << std::setprecision(3)
             << 100.0 * fr.confidence << " % CI, " << fr.mean_interval.samples << " batches of " << fr.batch_length
             << " s)";
    line << std::setprecision(4) << " over " << fr.start_time << " .. " << fr.end_time << " s"
         << (fr.start_detected ? " (steady-state start detected)" : " (start: output.startup_time)")
         << (fr.steady ? "" : ", NOT steady");
    return line.str();
}

}  // namespace screwdem::sim
