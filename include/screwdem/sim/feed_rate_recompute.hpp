#pragma once
/// \file
/// The feed-rate statistics of a finished run, recomputed from its output folder (run.h5 and
/// case.toml) with the estimators of this build: `screwdem summarize RUN_DIR`. A run made by an
/// older screwdem is thereby judged by the current steady-state test (docs/feed-rate.md) without
/// being run again. The inputs are the ones the run itself uses: the committed rows of
/// /outlet/removed with outlet ≥ 0, /timeseries/holdup_barrel_mass (the barrel's hold-up) and
/// /timeseries/mass_present (the feeder's whole hold-up, used with a barrel), τ of the first
/// rotating mesh and output.startup_time of the case.

#include <ostream>
#include <string>

#include "screwdem/measure/feed_rate.hpp"
#include "screwdem/scene/scene.hpp"

namespace screwdem::sim {

/// τ = 2π/|ω| of the first rotating mesh (the screw), 0 when nothing rotates [s].
double rotation_period(const scene::Scene& sc);

/// What recompute_feed_rate found.
struct RecomputedFeedRate {
    measure::FeedRateSummary summary;  ///< the statistics, as summary.json's feed_rate group holds them
    double rotation_period = 0.0;      ///< τ [s]; 0 without rotation
};

/// Recomputes the outlet statistics of the run in `run_dir`. Throws InputError (naming the file)
/// when run.h5 or case.toml is missing or unreadable, or the case has no outlet.
RecomputedFeedRate recompute_feed_rate(const std::string& run_dir);

/// `screwdem summarize RUN_DIR [--json FILE]`: prints the flat keys (FeedRateSummary::key_values,
/// text_values) as key=value lines and, with `json_path`, writes the feed_rate group as JSON.
/// Returns the exit code (0).
int run_summarize_command(const std::string& run_dir, const std::string& json_path, std::ostream& out);

}  // namespace screwdem::sim
