// The feed-rate record of a run (observers.hpp: FeedRateObserver): the discharge through the
// outlets, the hold-up in the barrel and the feeder, the net mass through the flow planes.

#include <algorithm>
#include <cmath>

#include "observers.hpp"
#include "screwdem/sim/feed_rate_recompute.hpp"
#include "screwdem/sim/terminal_report.hpp"

namespace screwdem::sim {

namespace {

/// The barrel of the first fixed mesh generated as "barrel": its cylinder x0 ≤ x ≤ x0 + L, r ≤ R_b
/// is the hold-up region of the feed-rate mass balance. Empty when the case has no such mesh.
std::optional<geometry::BarrelParams> holdup_barrel(const scene::Scene& sc) {
    for (const auto& m : sc.meshes) {
        if (m.generator != "barrel" || m.motion != scene::MeshWallSpec::Motion::fixed) continue;
        geometry::BarrelParams b;  // defaults as the generator's; the values were validated when it ran
        for (const auto& [k, v] : m.generator_parameters) {
            if (k == "x0") b.x0 = std::stod(v);
            else if (k == "radius") b.radius = std::stod(v);
            else if (k == "length") b.length = std::stod(v);
        }
        return b;
    }
    return std::nullopt;
}

/// Array `key` of the checkpoint, empty when it has none.
const std::vector<double>& array_of(const io::Checkpoint& c, const std::string& key) {
    static const std::vector<double> none;
    const auto it = c.arrays.find(key);
    return it == c.arrays.end() ? none : it->second;
}

}  // namespace

FeedRateObserver::FeedRateObserver(const scene::Scene& scene, const Simulation& sim)
    : scene_(scene), barrel_(holdup_barrel(scene)), plane_mass_(scene.output.flow_planes.size(), 0.0) {
    crossings_.start = sim.time();
    crossings_.plane_z = scene.output.flow_planes;
    record_start_ = sim.time();
}

void FeedRateObserver::add_columns(std::vector<io::SeriesColumn>& columns) const {
    if (barrel_) columns.push_back({"holdup_barrel_mass", "kg"});
    for (std::size_t k = 0; k < scene_.output.flow_planes.size(); ++k)
        columns.push_back({"plane_" + std::to_string(k) + "_mass", "kg"});
}

void FeedRateObserver::sample(RunContext& ctx) {
    if (ctx.sim.step_count() % 200 == 0) write_removed(ctx);
}

void FeedRateObserver::finish(RunContext& ctx, bool failed) {
    if (failed) write_removed(ctx);  // a run that did not fail wrote them with its last row
}

void FeedRateObserver::on_row(const Simulation& sim, double mass_present, std::vector<double>& row) {
    count_crossings(sim);
    if (barrel_) {
        const auto& p = sim.particles();
        const geometry::BarrelParams& b = *barrel_;
        double inside = 0;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3& x = p.position[i];
            if (x.x >= b.x0 && x.x <= b.x0 + b.length && x.y * x.y + x.z * x.z <= b.radius * b.radius)
                inside += p.mass[i];
        }
        row.push_back(inside);
        holdup_.times.push_back(sim.time());
        holdup_.mass.push_back(inside);
        feeder_holdup_.times.push_back(sim.time());
        feeder_holdup_.mass.push_back(mass_present);
    }
    row.insert(row.end(), plane_mass_.begin(), plane_mass_.end());
}

void FeedRateObserver::count_crossings(const Simulation& sim) {
    // Net mass through the axial planes: each sample compares every particle's axial position with
    // its position at the previous sample (periodic axes: minimum-image displacement, every image
    // of a plane counts), so a particle moving less than half the box per sample is counted exactly.
    const std::vector<double>& planes = scene_.output.flow_planes;
    if (planes.empty()) return;
    const int axis = scene_.output.flow_axis;
    const auto& p = sim.particles();
    const bool periodic = scene_.box.periodic(axis);
    const double L = scene_.box.length(axis);
    std::vector<double> interval(planes.size(), 0.0);
    std::unordered_map<std::uint64_t, double> now;
    now.reserve(p.size());
    for (std::size_t i = 0; i < p.size(); ++i) {
        const double x = p.position[i][axis];
        now.emplace(p.id[i], x);
        auto it = previous_axial_.find(p.id[i]);
        if (it == previous_axial_.end()) continue;
        const double x0 = it->second;
        double d = x - x0;
        if (periodic) d -= L * std::nearbyint(d / L);
        const double x1 = x0 + d;
        for (std::size_t k = 0; k < planes.size(); ++k) {
            double n = 0;
            if (periodic) n = std::floor((x1 - planes[k]) / L) - std::floor((x0 - planes[k]) / L);
            else n = (x0 < planes[k] && x1 >= planes[k]) ? 1.0 : ((x0 >= planes[k] && x1 < planes[k]) ? -1.0 : 0.0);
            interval[k] += n * p.mass[i];
        }
    }
    previous_axial_.swap(now);
    for (std::size_t k = 0; k < planes.size(); ++k) plane_mass_[k] += interval[k];
    crossings_.times.push_back(sim.time());
    crossings_.net_mass.insert(crossings_.net_mass.end(), interval.begin(), interval.end());
}

void FeedRateObserver::write_removed(RunContext& ctx) {
    auto recs = ctx.sim.take_removed();
    if (recs.empty()) return;
    for (const auto& r : recs)
        if (r.outlet != lost_outlet) {
            removal_times_.push_back(r.time);
            removal_masses_.push_back(r.mass);
        }
    std::vector<double> rows;
    rows.reserve(recs.size() * 11);
    for (const auto& r : recs)
        rows.insert(rows.end(), {r.time, static_cast<double>(r.id), r.mass, r.radius, r.position.x, r.position.y,
                                 r.position.z, r.velocity.x, r.velocity.y, r.velocity.z,
                                 r.outlet == lost_outlet ? -1.0 : static_cast<double>(r.outlet)});
    ctx.file.append_table_rows("/outlet/removed",
                               {{"time", "s"},
                                {"id", "1"},
                                {"mass", "kg"},
                                {"radius", "m"},
                                {"x", "m"},
                                {"y", "m"},
                                {"z", "m"},
                                {"vx", "m/s"},
                                {"vy", "m/s"},
                                {"vz", "m/s"},
                                {"outlet", "1"}},
                               rows);
}

void FeedRateObserver::save(io::Checkpoint& c) const {
    if (!scene_.output.flow_planes.empty()) {
        auto& ids = c.arrays["flow.previous_id"];
        auto& ax = c.arrays["flow.previous_axial"];
        std::vector<std::pair<std::uint64_t, double>> sorted(previous_axial_.begin(), previous_axial_.end());
        std::sort(sorted.begin(), sorted.end());
        for (const auto& [id, x] : sorted) {
            ids.push_back(static_cast<double>(id));  // ids < 2^53
            ax.push_back(x);
        }
        c.arrays["flow.plane_mass"] = plane_mass_;
        c.arrays["flow.crossing_times"] = crossings_.times;
        c.arrays["flow.crossing_net_mass"] = crossings_.net_mass;
    }
    // The discharge so far, so that the feed-rate statistics of a restarted run cover all of it.
    c.arrays["outlet.removal_times"] = removal_times_;
    c.arrays["outlet.removal_masses"] = removal_masses_;
    c.arrays["holdup.times"] = holdup_.times;
    c.arrays["holdup.mass"] = holdup_.mass;
    c.arrays["feeder_holdup.times"] = feeder_holdup_.times;
    c.arrays["feeder_holdup.mass"] = feeder_holdup_.mass;
}

void FeedRateObserver::load(const io::Checkpoint& c) {
    const auto pair = [&](const char* a, const char* b, std::vector<double>& x, std::vector<double>& y) {
        if (array_of(c, a).size() != array_of(c, b).size()) return;
        x = array_of(c, a);
        y = array_of(c, b);
    };
    pair("holdup.times", "holdup.mass", holdup_.times, holdup_.mass);
    pair("feeder_holdup.times", "feeder_holdup.mass", feeder_holdup_.times, feeder_holdup_.mass);
    pair("outlet.removal_times", "outlet.removal_masses", removal_times_, removal_masses_);
    // The discharge record starts at t = 0, also after a restart that carried it over (checkpoints
    // of older screwdem versions did not: then at the checkpoint's time).
    restored_discharge_ = c.arrays.count("outlet.removal_times") > 0;
    if (restored_discharge_) record_start_ = 0.0;
    const auto &ids = array_of(c, "flow.previous_id"), &ax = array_of(c, "flow.previous_axial"),
               &pm = array_of(c, "flow.plane_mass");
    if (ids.size() != ax.size() || pm.size() != scene_.output.flow_planes.size()) return;
    // A restart continues the net mass through the planes and its last sample's positions.
    for (std::size_t i = 0; i < ids.size(); ++i) previous_axial_.emplace(static_cast<std::uint64_t>(ids[i]), ax[i]);
    plane_mass_ = pm;
    crossings_.times = array_of(c, "flow.crossing_times");
    crossings_.net_mass = array_of(c, "flow.crossing_net_mass");
    if (!crossings_.times.empty()) crossings_.start = 0.0;
}

FeedRateFacts FeedRateObserver::summarize(const Simulation& sim, bool restarted, std::ostream& err, std::string& line) {
    FeedRateFacts ff;
    double feed_start = scene_.output.startup_time;
    ff.rotation_period = rotation_period(scene_);
    if (!scene_.outlets.empty()) {
        // Feed rate through the outlets (docs/feed-rate.md): τ from the first rotating mesh; the
        // statistics start where steady state is detected unless output.startup_time > 0 is given.
        measure::FeedRateOptions fo;
        fo.start_up = scene_.output.startup_time > 0 ? measure::FeedRateOptions::StartUp::given
                                                     : measure::FeedRateOptions::StartUp::detect;
        fo.start_time = scene_.output.startup_time;
        fo.origin = record_start_;
        fo.end_time = sim.time();
        fo.rotation_period = ff.rotation_period;
        fo.holdup = std::move(holdup_);
        fo.feeder_holdup = std::move(feeder_holdup_);
        if (ff.rotation_period == 0) fo.windows_in_seconds = {0.01, 0.05, 0.1};
        ff.outlets = true;
        ff.outlet = measure::summarize_feed_rate(removal_times_, removal_masses_, fo);
        const auto& fr = ff.outlet;
        feed_start = fr.start_time;
        if (restarted && !restored_discharge_)
            ff.restart_note =
                "restarted from a checkpoint without the discharge record (older screwdem): statistics "
                "cover the discharge after the restart only";
        line = feed_rate_line(fr);
        if (!(fr.end_time > fr.start_time) || fr.events == 0)
            err << "warning: the feed-rate statistics window (" << fr.start_time << ", " << fr.end_time
                << "] s holds no discharge: " << fr.note << "; the statistics are undefined (null in summary.json)\n";
        else if (!fr.steady)
            err << "warning: feed-rate statistics do not describe a steady state: " << fr.steady_note << "\n";
    }
    const std::vector<double>& planes = scene_.output.flow_planes;
    if (!planes.empty() && crossings_.times.size() > 1) {
        // The first sample only initialises the positions: drop its (zero) interval.
        measure::PlaneCrossingSeries c = crossings_;
        c.start = c.times.front();
        c.times.erase(c.times.begin());
        c.net_mass.erase(c.net_mass.begin(), c.net_mass.begin() + static_cast<std::ptrdiff_t>(planes.size()));
        measure::FeedRateOptions fo;
        fo.start_time = feed_start;  // the outlet's (detected or given) start, so the rates compare
        fo.origin = c.start;
        fo.end_time = sim.time();
        fo.rotation_period = ff.rotation_period;
        if (fo.rotation_period == 0) fo.windows_in_seconds = {0.01, 0.05, 0.1};
        ff.planes = measure::summarize_plane_crossings(c, fo);
        ff.plane_positions = planes;
    }
    return ff;
}

}  // namespace screwdem::sim
