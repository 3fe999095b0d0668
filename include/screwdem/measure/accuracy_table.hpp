#pragma once
/// \file
/// The measured accuracy-cost table and the lookups `screwdem check` makes in it: for a case's
/// setting of a knob (time step, Young's modulus, skin, CG width), the error band of each measured
/// observable, the predicted cost, and the cheapest measured setting within a target error.
///
/// The table is what tools/accuracy_cost measures (docs/accuracy-cost.md): one row per knob setting,
/// reference problem and observable, with the relative error against the knob's most accurate
/// setting, the run-to-run noise of that observable, and the CPU time of the run. Nothing is
/// extrapolated: a setting outside the measured range gets no estimate, and says so.

#include <optional>
#include <map>
#include <string>
#include <vector>

namespace screwdem::measure {

/// One measured row.
struct AccuracyRow {
    std::string knob;  ///< "dt" (dt / t_Rayleigh), "E" (Young's modulus [Pa]), "skin" (skin / mean d), "cg" (width / d)
    double setting = 0;      ///< the knob's value in the unit above
    std::string problem;     ///< the reference problem measured (e.g. co3, screw, column, column_cg)
    std::string observable;  ///< what was measured on it (e.g. restitution, feed_rate)
    double error = 0;        ///< |relative error| against the knob's most accurate setting
    double noise = 0;        ///< run-to-run spread of the observable (relative); errors below it are noise
    double cpu_seconds = 0;  ///< median CPU time of the run [s]
    int line = 0;            ///< line in the table file (for messages)
};

/// The rows of a table and where they came from.
struct AccuracyTable {
    std::string source;  ///< file name for messages
    std::vector<AccuracyRow> rows;
    /// The case file each problem was measured on (problem -> path relative to the repository),
    /// from the comment lines `# measured on: <problem> = <path>`; problems without one are absent.
    std::map<std::string, std::string> measured_on;
    /// The distinct (problem, observable) pairs measured for `knob`, in table order.
    std::vector<std::pair<std::string, std::string>> observables(const std::string& knob) const;
    /// The distinct settings measured for `knob`, ascending.
    std::vector<double> settings(const std::string& knob) const;
};

/// Parses the CSV text of a table: a header naming at least knob, setting, problem, observable,
/// error, noise, cpu_seconds (any order, more columns ignored), then one row per line; '#' lines
/// are comments, of which `# measured on: <problem> = <path>` fills `measured_on`. Throws InputError naming `source`, the line and the column at fault.
AccuracyTable parse_accuracy_table(const std::string& csv_text, const std::string& source);

/// What the table says about one observable at one setting.
struct ErrorBand {
    bool in_range = false;              ///< setting within the measured settings of the knob
    double low = 0, high = 0;           ///< errors measured at the two settings that bracket it (low <= high)
    double noise = 0;                   ///< the observable's noise: a band below it is noise, not error
    double range_lo = 0, range_hi = 0;  ///< measured settings of the knob
};

/// The error band of (problem, observable) for `knob` at `setting`: the errors at the measured
/// settings bracketing it (at a measured setting, that row's error). nullopt when the table has no
/// row for it.
std::optional<ErrorBand> error_band(const AccuracyTable& t, const std::string& knob, const std::string& problem,
                                    const std::string& observable, double setting);

/// CPU cost at `to` relative to `from` for `knob`, averaged (geometric mean) over the problems,
/// each interpolated log-log between measured settings. nullopt when either is out of range.
std::optional<double> cost_ratio(const AccuracyTable& t, const std::string& knob, double from, double to);

/// A measured setting that keeps every observable of the knob within the target.
struct Suggestion {
    double setting = 0;
    double cost_ratio = 1;  ///< its CPU cost relative to the case's setting (nullopt-free: 1 when not known)
    bool cost_known = false;
    double worst_error = 0;  ///< the largest error of its observables (noise counted as 0)
};

/// The cheapest measured setting of `knob` whose error for every observable is at most `target`
/// (an error within the observable's noise counts as within), cost measured relative to
/// `current`. nullopt when no measured setting meets the target.
std::optional<Suggestion> cheapest_within(const AccuracyTable& t, const std::string& knob, double target, double current);

}  // namespace screwdem::measure
