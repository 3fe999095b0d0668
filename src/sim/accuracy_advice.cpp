#include "screwdem/sim/accuracy_advice.hpp"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <string>

#include "screwdem_accuracy_table.h"

namespace screwdem::sim {

namespace {

std::string percent(double e) {
    char b[32];
    std::snprintf(b, sizeof b, e < 0.001 ? "%.2g %%" : "%.2f %%", 100.0 * e);
    return b;
}

std::string value_text(const std::string& knob, double v) {
    char b[48];
    if (knob == "E") std::snprintf(b, sizeof b, "%.3g Pa", v);
    else if (knob == "dt") std::snprintf(b, sizeof b, "%.3g t_R", v);
    else std::snprintf(b, sizeof b, "%.3g d", v);
    return b;
}

const char* knob_title(const std::string& knob) {
    if (knob == "dt") return "time step dt/t_R";
    if (knob == "E") return "Young's modulus";
    if (knob == "skin") return "Verlet skin";
    return "CG width";
}

/// The case key that sets a knob to `v` (in the table's unit), for the suggestion line.
std::string key_for(const std::string& knob, double v) {
    char b[160];
    if (knob == "dt") std::snprintf(b, sizeof b, "time.rayleigh_fraction = %g", v);
    else if (knob == "E") std::snprintf(b, sizeof b, "youngs_modulus = %g of the materials", v);
    else if (knob == "skin") std::snprintf(b, sizeof b, "neighbour.skin = %g x the mean diameter", v);
    else std::snprintf(b, sizeof b, "[[cg]] width = %g x the mean diameter", v);
    return b;
}

/// The most accurate measured setting of a knob (the table's errors are measured against it).
double reference_setting(const measure::AccuracyTable& t, const std::string& knob) {
    const auto s = t.settings(knob);
    if (s.empty()) return 0;
    return (knob == "dt" || knob == "cg") ? s.front() : s.back();  // smallest step/width, stiffest E, largest skin
}

}  // namespace

const measure::AccuracyTable& measured_accuracy_table() {
    static const measure::AccuracyTable table =
        measure::parse_accuracy_table(screwdem_accuracy_table_csv, "docs/data/accuracy_table.csv (compiled in)");
    return table;
}

bool is_measured_case(const std::string& case_path, const std::string& measured_path) {
    const auto parts = [](const std::string& p) {
        std::vector<std::string> v;
        for (const auto& part : std::filesystem::path(p).lexically_normal())
            if (!part.empty() && part != "." && part != "/") v.push_back(part.string());
        return v;
    };
    const auto a = parts(case_path), b = parts(measured_path);
    if (a.empty() || b.empty()) return false;
    // The same file and parent folders, from the file upwards, as far as the shorter path goes.
    return std::equal(a.rbegin(), a.rbegin() + static_cast<std::ptrdiff_t>(std::min(a.size(), b.size())), b.rbegin());
}

std::vector<std::pair<std::string, double>> case_knob_values(const Simulation& sim, const scene::Scene& sc) {
    std::vector<std::pair<std::string, double>> k;
    const double d = 2.0 * sim.mean_radius();
    k.emplace_back("dt", sim.dt() / sim.time_scales().rayleigh_time);
    double e_min = 0;
    for (const auto& m : sc.materials) e_min = e_min == 0 ? m.youngs_modulus : std::min(e_min, m.youngs_modulus);
    if (e_min > 0) k.emplace_back("E", e_min);
    if (d > 0) k.emplace_back("skin", sim.skin() / d);
    double w = 0;
    for (const auto& c : sc.coarse_graining) w = std::max(w, c.width);
    if (w > 0 && d > 0) k.emplace_back("cg", w / d);
    return k;
}

void print_accuracy_advice(const measure::AccuracyTable& table, const std::vector<std::pair<std::string, double>>& knobs,
                           std::optional<double> target_error, std::ostream& out, const std::string& case_path) {
    std::vector<std::string> problems;
    for (const auto& r : table.rows)
        if (std::find(problems.begin(), problems.end(), r.problem) == problems.end()) problems.push_back(r.problem);
    std::string names, own;
    for (const auto& p : problems) {
        const auto m = table.measured_on.find(p);
        if (m != table.measured_on.end() && is_measured_case(case_path, m->second))
            own += (own.empty() ? "" : ", ") + p + " (" + m->second + ")";
        else names += (names.empty() ? "" : ", ") + p;
    }
    out << "accuracy        measured errors (docs/accuracy-cost.md), relative to each knob's most accurate setting: ";
    if (own.empty()) out << "of the reference problems " << names << "; not measured on this case\n";
    else
        out << "problem " << own << " measured on this case" << (names.empty() ? "" : "; reference problems " + names)
            << "\n";
    for (const auto& [knob, value] : knobs) {
        const auto obs = table.observables(knob);
        if (obs.empty()) continue;
        const double ref = reference_setting(table, knob);
        out << "  " << knob_title(knob) << " " << value_text(knob, value) << ":";
        bool outside = false;
        for (const auto& [problem, observable] : obs) {
            const auto b = measure::error_band(table, knob, problem, observable, value);
            out << "\n    " << problem << " " << observable << ": ";
            if (!b->in_range) {
                out << "outside the measured range " << value_text(knob, b->range_lo) << " .. "
                    << value_text(knob, b->range_hi) << ", no estimate";
                outside = true;
            } else if (b->high <= b->noise) {
                out << "within its run-to-run noise (" << percent(b->high) << " <= " << percent(b->noise) << ")";
            } else {
                out << (b->low == b->high ? percent(b->high) : percent(b->low) + " .. " + percent(b->high));
                if (b->noise > 0) out << " (noise " << percent(b->noise) << ")";
            }
        }
        if (const auto c = measure::cost_ratio(table, knob, ref, value)) {
            char b[32];
            std::snprintf(b, sizeof b, "%.3g", *c);
            out << "\n    CPU cost " << b << " x that of " << value_text(knob, ref) << " (the most accurate measured)";
        } else if (outside) out << "\n    CPU cost: not predicted outside the measured range";
        if (target_error) {
            const auto s = measure::cheapest_within(table, knob, *target_error, value);
            out << "\n    within " << percent(*target_error) << ": ";
            if (!s) {
                out << "no measured setting keeps every observable within it";
            } else {
                out << "cheapest measured " << value_text(knob, s->setting) << " (" << key_for(knob, s->setting) << "; "
                    << (s->worst_error > 0 ? "worst error " + percent(s->worst_error)
                                           : std::string("errors within noise"))
                    << ")";
                if (s->cost_known) {
                    char b[64];
                    std::snprintf(b, sizeof b, ", CPU %.2f x the case's setting", s->cost_ratio);
                    out << b;
                }
            }
        }
        out << "\n";
    }
}

}  // namespace screwdem::sim
