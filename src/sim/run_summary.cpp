#include "screwdem/sim/run_summary.hpp"

#include <cmath>
#include <cstdio>
#include <sstream>

#include "screwdem/sim/build_info.hpp"

namespace screwdem::sim {

io::JsonObject quantity(double value, std::string_view unit) {
    io::JsonObject q;
    q.set("value", std::isfinite(value) ? io::JsonValue(value) : io::JsonValue());
    q.set("unit", std::string(unit));
    return q;
}

io::JsonObject count(std::uint64_t value) {
    io::JsonObject q;
    q.set("value", static_cast<unsigned long long>(value));
    q.set("unit", "1");
    return q;
}

io::JsonObject quantity(const Vec3& value, std::string_view unit) {
    io::JsonObject q;
    q.set("value", std::vector<double>{value.x, value.y, value.z});
    q.set("unit", std::string(unit));
    return q;
}

namespace {

/// A positive length that is 0 when it was never computed (empty window): undefined.
double defined_if_positive(double v) { return v > 0.0 ? v : std::nan(""); }

/// An interval's ends are defined only with two or more independent samples.
double interval_end(double v, int samples) { return samples >= 2 ? v : std::nan(""); }

}  // namespace

namespace {

/// The interval of the mean rate: its ends, half width, batches and batch length.
io::JsonObject mean_interval_json(const measure::FeedRateSummary& s) {
    io::JsonObject i;
    const int n = s.mean_interval.samples;
    i.set("low", quantity(interval_end(s.mean_interval.low, n), "kg/s"));
    i.set("high", quantity(interval_end(s.mean_interval.high, n), "kg/s"));
    i.set("half_width", quantity(interval_end(s.mean_interval.half_width, n), "kg/s"));
    i.set("batches", count(static_cast<std::uint64_t>(std::max(0, n))));
    i.set("batch_length", quantity(defined_if_positive(s.batch_length), "s"));
    return i;
}

/// Statistics of the mass in windows of each length, keyed by the window's label.
io::JsonObject windows_json(const measure::FeedRateSummary& s) {
    io::JsonObject windows;
    for (const auto& w : s.windows) {
        io::JsonObject x;
        const int blocks = w.cv_interval.samples;
        x.set("length", quantity(w.window, "s"));
        x.set("count", count(static_cast<std::uint64_t>(std::max(0, w.windows))));
        x.set("mean", quantity(w.windows >= 1 ? w.mean : std::nan(""), "kg/s"));
        x.set("std", quantity(w.windows >= 2 ? w.std_dev : std::nan(""), "kg/s"));
        x.set("cv", quantity(w.windows >= 2 ? w.cv : std::nan(""), "1"));
        x.set("cv_low", quantity(interval_end(w.cv_interval.low, blocks), "1"));
        x.set("cv_high", quantity(interval_end(w.cv_interval.high, blocks), "1"));
        x.set("cv_blocks", count(static_cast<std::uint64_t>(std::max(0, blocks))));
        windows.set(w.label, std::move(x));
    }
    return windows;
}

/// The dominant frequency of the discharge, also per rotation (τ > 0).
io::JsonObject spectrum_json(const measure::FeedRateSummary& s, double tau) {
    io::JsonObject p;
    p.set("dominant_frequency", quantity(s.peak.frequency_hz, "Hz"));
    p.set("dominant_frequency_per_rotation", quantity(tau > 0.0 ? s.peak.per_rotation : std::nan(""), "1"));
    p.set("resolution", quantity(s.peak.resolution_hz, "Hz"));
    p.set("relative_power", quantity(s.peak.relative_power, "1"));
    return p;
}

/// A hold-up balance (the barrel's or the feeder's); `inflow_key` names its inflow ("inflow",
/// "supply"). The imbalance fraction is the drift over the mean rate of a non-empty window.
io::JsonObject balance_json(const measure::MassBalance& m, const char* inflow_key, bool window, double mean_rate) {
    io::JsonObject b;
    const bool tested = std::isfinite(m.drift.half_width);
    b.set("holdup_mean", quantity(m.holdup_mean, "kg"));
    b.set("holdup_drift", quantity(m.drift.value, "kg/s"));
    b.set("holdup_drift_half_width", quantity(m.drift.half_width, "kg/s"));
    b.set(inflow_key, quantity(m.inflow, "kg/s"));
    b.set("agrees", tested ? io::JsonValue(m.agrees) : io::JsonValue());
    b.set("imbalance_fraction", quantity(window && mean_rate != 0.0 ? m.drift.value / mean_rate : std::nan(""), "1"));
    return b;
}

/// The trend of the batch rates: slope with its interval, change over the window, agreement with 0.
io::JsonObject trend_json(const measure::FeedRateSummary& s, bool window) {
    io::JsonObject t;
    const int n = s.trend.slope.samples;
    t.set("slope", quantity(s.trend.slope.value, "kg/s^2"));
    t.set("low", quantity(s.trend.tested ? s.trend.slope.low : std::nan(""), "kg/s^2"));
    t.set("high", quantity(s.trend.tested ? s.trend.slope.high : std::nan(""), "kg/s^2"));
    t.set("half_width", quantity(s.trend.tested ? s.trend.slope.half_width : std::nan(""), "kg/s^2"));
    t.set("batches", count(static_cast<std::uint64_t>(std::max(0, n))));
    t.set("change_fraction", quantity(window ? s.trend.change_fraction : std::nan(""), "1"));
    t.set("agrees", s.trend.tested ? io::JsonValue(s.trend.agrees) : io::JsonValue());
    return t;
}

}  // namespace

io::JsonObject feed_rate_json(const measure::FeedRateSummary& s, double tau) {
    io::JsonObject o;
    const bool window = s.end_time > s.start_time;  // a non-empty measurement window (t0, t1]
    o.set("rotation_period", quantity(tau > 0.0 ? tau : std::nan(""), "s"));
    o.set("valid", s.valid);
    if (!s.note.empty()) o.set("note", s.note);
    o.set("steady", s.steady);
    if (!s.steady_note.empty()) o.set("steady_note", s.steady_note);
    o.set("start_detected", s.start_detected);
    o.set("start_method", s.start_method());
    o.set("steady_start_rate", quantity(s.detection.rate_start, "s"));
    o.set("steady_start_holdup", quantity(s.detection.holdup_start, "s"));
    o.set("steady_start_feeder", quantity(s.detection.feeder_start, "s"));
    o.set("start_time", quantity(s.start_time, "s"));
    o.set("end_time", quantity(s.end_time, "s"));
    o.set("events", count(static_cast<std::uint64_t>(s.events)));
    o.set("total_mass", quantity(s.total_mass, "kg"));
    o.set("mean", quantity(window ? s.mean_rate : std::nan(""), "kg/s"));
    o.set("confidence", quantity(s.confidence, "1"));
    o.set("mean_interval", mean_interval_json(s));
    o.set("bin_width", quantity(defined_if_positive(s.series.bin_width), "s"));
    o.set("windows", windows_json(s));
    o.set("spectrum", spectrum_json(s, tau));
    if (s.balance.measured) o.set("mass_balance", balance_json(s.balance, "inflow", window, s.mean_rate));
    o.set("trend", trend_json(s, window));
    if (s.feeder_balance.measured)
        o.set("feeder_balance", balance_json(s.feeder_balance, "supply", window, s.mean_rate));
    return o;
}

io::JsonObject timing_json(const StageTimes& stages, double loop, double setup, double particle_steps) {
    io::JsonObject t;
    t.set("loop_wall_time", quantity(loop, "s"));
    t.set("setup_wall_time", quantity(setup, "s"));
    t.set("particle_steps_per_second", quantity(loop > 0.0 ? particle_steps / loop : std::nan(""), "1/s"));
    io::JsonObject st;
    for (const StageRow& r : stage_rows(stages, loop)) {
        io::JsonObject x;
        x.set("time", quantity(r.seconds, "s"));
        x.set("fraction", quantity(loop > 0.0 ? r.seconds / loop : std::nan(""), "1"));
        st.set(r.name, std::move(x));
    }
    t.set("stages", std::move(st));
    return t;
}

namespace {

/// The program group: name, version, commit, build and how it was called.
io::JsonObject program_json(const RunFacts& r) {
    const BuildInfo& b = build_info();
    io::JsonObject p;
    p.set("name", "screwdem");
    p.set("version", b.version);
    p.set("commit", b.commit);
    p.set("modified", b.dirty == "unknown" ? io::JsonValue() : io::JsonValue(b.dirty == "yes"));
    p.set("build_type", b.build_type);
    p.set("compiler", b.compiler);
    p.set("openmp", b.openmp);
    p.set("command_line", r.command_line);
    p.set("start_date", r.start_date);
    p.set("date", iso8601_utc_now());
    return p;
}

/// The case group: file, title, hash, composed law and effects.
io::JsonObject case_json(const RunFacts& r) {
    io::JsonObject c;
    c.set("file", r.case_file);
    c.set("title", r.case_title);
    c.set("hash", r.case_hash);
    c.set("contact_law", r.contact_law);
    c.set("effects", r.effects);
    return c;
}

/// The run group: steps, time step and time scales, threads, neighbour rebuilds and sorts.
io::JsonObject run_json(const RunFacts& r) {
    io::JsonObject u;
    u.set("steps", count(r.steps));
    u.set("first_step", count(r.first_step));
    if (!r.restarted_from.empty()) u.set("restarted_from", r.restarted_from);
    u.set("dt", quantity(r.dt, "s"));
    u.set("end_time", quantity(r.end_time, "s"));
    u.set("simulated_time", quantity(r.simulated_time, "s"));
    u.set("rayleigh_time", quantity(r.rayleigh_time, "s"));
    u.set("contact_time", quantity(r.contact_time, "s"));
    u.set("threads", count(r.threads));
    u.set("neighbour_rebuilds", count(r.neighbour_rebuilds));
    u.set("particle_sorts", count(r.particle_sorts));
    return u;
}

/// The particles group: counts, largest overlap, energies at the end.
io::JsonObject particles_json(const RunFacts& r) {
    io::JsonObject p;
    p.set("present", count(r.particles_present));
    p.set("inserted", count(r.particles_inserted));
    p.set("removed", count(r.particles_removed));
    p.set("lost", count(r.particles_lost));
    p.set("max_overlap_ratio", quantity(r.max_overlap_ratio, "1"));
    p.set("kinetic_energy", quantity(r.kinetic_energy, "J"));
    p.set("rotational_energy", quantity(r.rotational_energy, "J"));
    return p;
}

/// What each dense fill reached, keyed insertion_<k>.
io::JsonObject fills_json(const std::vector<FillSummary>& fills) {
    io::JsonObject o;
    for (const FillSummary& fill : fills) {
        io::JsonObject g;
        g.set("particles", count(fill.particles));
        g.set("volume_fraction", quantity(fill.volume_fraction, "1"));
        g.set("max_overlap_ratio", quantity(fill.max_overlap_ratio, "1"));
        g.set("free_volume", quantity(fill.free_volume, "m^3"));
        o.set("insertion_" + std::to_string(fill.insertion), std::move(g));
    }
    return o;
}

/// One feed-rate group per flow plane with its position, keyed plane_<k>.
io::JsonObject flow_planes_json(const FeedRateFacts& f) {
    io::JsonObject planes;
    for (std::size_t k = 0; k < f.planes.size(); ++k) {
        io::JsonObject p;
        p.set("position", quantity(k < f.plane_positions.size() ? f.plane_positions[k] : std::nan(""), "m"));
        const io::JsonObject plane = feed_rate_json(f.planes[k], f.rotation_period);
        for (const auto& [key, v] : plane.members()) p.set(key, v);
        planes.set("plane_" + std::to_string(k), std::move(p));
    }
    return planes;
}

/// The loads on the mesh walls (by name) and on the box walls ("box").
io::JsonObject walls_json(const RunFacts& r) {
    io::JsonObject w;
    for (const WallLoad& m : r.walls) {
        io::JsonObject x;
        x.set("motion", m.motion);
        x.set("force", quantity(m.force, "N"));
        x.set("torque", quantity(m.torque, "N m"));
        w.set(m.name, std::move(x));
    }
    if (r.box_walls) {
        io::JsonObject x;
        x.set("force", quantity(r.box_force, "N"));
        w.set("box", std::move(x));
    }
    return w;
}

/// The coarse-graining group: samples, their time and the cost of one in average steps.
io::JsonObject cg_json(const RunFacts& r) {
    io::JsonObject c;
    c.set("samples", count(r.cg_samples));
    c.set("time", quantity(r.cg_seconds, "s"));
    const double steps = static_cast<double>(r.steps - std::min(r.steps, r.first_step));
    const double per_step = steps > 0 ? r.loop_seconds / steps : 0.0;
    // Cost of one sample in units of the wall time of an average step [-].
    c.set("cost_per_sample_in_steps",
          quantity(r.cg_samples > 0 && per_step > 0 ? r.cg_seconds / static_cast<double>(r.cg_samples) / per_step
                                                    : std::nan(""),
                   "1"));
    return c;
}

}  // namespace

io::JsonObject run_summary_json(const RunFacts& r, const FeedRateFacts& f) {
    io::JsonObject s;
    s.set("status", r.status);
    if (!r.failure.empty()) s.set("failure", r.failure);
    s.set("program", program_json(r));
    s.set("case", case_json(r));
    s.set("run", run_json(r));
    s.set("particles", particles_json(r));
    if (!r.fills.empty()) s.set("fills", fills_json(r.fills));
    if (f.outlets) {
        io::JsonObject fr = feed_rate_json(f.outlet, f.rotation_period);
        if (!f.restart_note.empty()) fr.set("restart_note", f.restart_note);
        s.set("feed_rate", std::move(fr));
    }
    if (!f.planes.empty()) s.set("flow_planes", flow_planes_json(f));
    if (!r.walls.empty() || r.box_walls) s.set("walls", walls_json(r));
    if (r.cg) s.set("cg", cg_json(r));
    s.set("timing", timing_json(r.stages, r.loop_seconds, r.setup_seconds, r.particle_steps));
    return s;
}

std::vector<std::string> feed_rate_window_warnings(const scene::Scene& sc, std::size_t particles_at_start) {
    std::vector<std::string> w;
    const bool measured = !sc.outlets.empty() || !sc.output.flow_planes.empty();
    if (!measured) return w;
    const char* what = !sc.outlets.empty() ? (sc.output.flow_planes.empty() ? "feed-rate" : "feed-rate and flow-plane")
                                           : "flow-plane";
    if (sc.output.startup_time > 0.0 && sc.time.end_time <= sc.output.startup_time) {
        std::ostringstream s;
        s << "warning: the " << what << " statistics window is empty: time.end_time = " << sc.time.end_time
          << " s is not after output.startup_time = " << sc.output.startup_time
          << " s, so every statistic will be undefined (null in summary.json); run longer (--set time.end_time="
          << 2.0 * sc.output.startup_time << ") or lower output.startup_time (0: detect the steady-state start)";
        w.push_back(s.str());
    }
    bool rate_insertion = false;
    for (const auto& ins : sc.insertions) rate_insertion |= ins.kind == scene::InsertionSpec::Kind::rate;
    if (!sc.outlets.empty() && particles_at_start == 0 && !rate_insertion)
        w.push_back("warning: no discharge expected: the case has " + std::to_string(sc.outlets.size()) +
                    " outlet(s) but no particles and no rate insertion, so the feed-rate statistics window will be "
                    "empty (null in summary.json); add an [[insertion]] or [[import]]");
    return w;
}

}  // namespace screwdem::sim
