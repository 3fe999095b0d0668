#pragma once
// Private to the sim module: the observers of `screwdem run` (screwdem/sim/observer.hpp), in the
// order run_case calls them: coarse-graining, feed-rate record, time series, snapshots, wall
// stress, checkpoints.

#include <cstdint>
#include <memory>
#include <optional>
#include <ostream>
#include <string>
#include <unordered_map>
#include <vector>

#include "cg_output.hpp"
#include "schedule.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/measure/feed_rate.hpp"
#include "screwdem/sim/observer.hpp"
#include "screwdem/sim/run_summary.hpp"
#include "snapshot_output.hpp"

namespace screwdem::sim {

/// The [[cg]] blocks: sampled on the steps that recorded their contacts, written at the end.
class CoarseGrainingObserver final : public Observer {
public:
    CoarseGrainingObserver(const scene::Scene& scene, const Simulation& sim, std::ostream& warn)
        : cg_(scene, sim), warn_(warn) {}
    void prepare(RunContext& ctx) override;
    void sample(RunContext& ctx) override;
    void finish(RunContext& ctx, bool failed) override;
    void save(io::Checkpoint& c) const override { cg_.save(c); }
    void load(const io::Checkpoint& c) override { cg_.load(c, warn_); }
    const CoarseGrainingOutput& output() const { return cg_; }

private:
    CoarseGrainingOutput cg_;
    std::ostream& warn_;
    bool due_ = false;  ///< the coming step records contacts for a [[cg]]
};

/// The discharge and hold-up record behind the feed-rate statistics (docs/feed-rate.md): every
/// removed particle (appended to run.h5 /outlet/removed), the mass inside the barrel and in the
/// whole feeder, and the net mass through the flow planes at each time-series row.
class FeedRateObserver final : public Observer {
public:
    FeedRateObserver(const scene::Scene& scene, const Simulation& sim);
    /// Every 200 steps: the removal records so far into run.h5.
    void sample(RunContext& ctx) override;
    void flush(RunContext& ctx) override { write_removed(ctx); }
    void finish(RunContext& ctx, bool failed) override;
    void save(io::Checkpoint& c) const override;
    void load(const io::Checkpoint& c) override;
    /// The time-series columns this record adds (barrel hold-up, plane masses) after mass_present.
    void add_columns(std::vector<io::SeriesColumn>& columns) const;
    /// At a time-series row: records the hold-up and the plane crossings since the last row and
    /// appends their columns to `row` (`mass_present`: of every particle [kg]).
    void on_row(const Simulation& sim, double mass_present, std::vector<double>& row);
    /// The removal records since the last call into run.h5 and the discharge record.
    void write_removed(RunContext& ctx);
    /// The feed-rate statistics of the run (warnings on `err`) and the line for the terminal.
    FeedRateFacts summarize(const Simulation& sim, bool restarted, std::ostream& err, std::string& line);

private:
    void count_crossings(const Simulation& sim);

    const scene::Scene& scene_;
    std::optional<geometry::BarrelParams> barrel_;              ///< the hold-up region (first fixed barrel mesh)
    std::vector<double> removal_times_, removal_masses_;        ///< outlet discharge [s], [kg]
    measure::HoldUpSeries holdup_, feeder_holdup_;              ///< mass in the barrel, in the feeder
    std::unordered_map<std::uint64_t, double> previous_axial_;  ///< position at the last row, by id [m]
    std::vector<double> plane_mass_;                            ///< net mass through each plane so far [kg]
    measure::PlaneCrossingSeries crossings_;
    bool restored_discharge_ = false;  ///< the checkpoint carried the discharge before it
    double record_start_ = 0.0;        ///< the discharge record starts here [s]
};

/// The time series of run.h5 (/timeseries): one row at t = 0 and every timeseries_interval.
class TimeSeriesObserver final : public Observer {
public:
    TimeSeriesObserver(const scene::Scene& scene, const Simulation& sim, FeedRateObserver& feed);
    /// The columns after the standard ones, in row order (for io::RunFileOptions::extra_series).
    std::vector<io::SeriesColumn> columns(const Simulation& sim) const;
    void initialise(RunContext& ctx) override;
    void prepare(RunContext& ctx) override;
    void sample(RunContext& ctx) override;
    void finish(RunContext& ctx, bool failed) override;
    /// The largest overlap / radius seen in a row [-].
    double max_overlap_seen() const { return max_overlap_seen_; }

private:
    void row(RunContext& ctx);

    FeedRateObserver& feed_;
    Schedule schedule_;
    double max_overlap_seen_ = 0.0;
    std::uint64_t last_row_step_ = ~std::uint64_t{0};
};

/// Particle snapshots and the mesh frames with them.
class SnapshotObserver final : public Observer {
public:
    SnapshotObserver(const scene::Scene& scene, const Simulation& sim, bool restarted)
        : snapshots_(scene, sim, restarted) {}
    void initialise(RunContext& ctx) override;
    void prepare(RunContext& ctx) override { snapshots_.prepare(ctx.sim, ctx.total_steps); }
    void sample(RunContext& ctx) override;
    void finish(RunContext& ctx, bool failed) override;

private:
    void write(RunContext& ctx);

    SnapshotOutput snapshots_;
    std::uint64_t last_step_ = ~std::uint64_t{0};
};

/// The binned wall stress of the meshes (its sums are in the simulation's checkpoint), written at
/// the end.
class WallStressObserver final : public Observer {
public:
    void finish(RunContext& ctx, bool failed) override;
};

/// Checkpoints every checkpoint_interval and at the end of a run that did not fail: the
/// simulation's state and every observer's.
class CheckpointObserver final : public Observer {
public:
    /// `observers`: those whose state goes into each checkpoint; `case_text`: the case identity.
    CheckpointObserver(const scene::Scene& scene, const Simulation& sim,
                       const std::vector<std::unique_ptr<Observer>>& observers, std::string case_text);
    void sample(RunContext& ctx) override;
    void finish(RunContext& ctx, bool failed) override;

private:
    void write(RunContext& ctx);

    const std::vector<std::unique_ptr<Observer>>& observers_;
    std::string case_text_;
    Schedule schedule_;
};

}  // namespace screwdem::sim
