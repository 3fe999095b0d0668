#include "screwdem/sim/feed_rate_recompute.hpp"

#include <cmath>
#include <cstdio>
#include <filesystem>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/io/hdf5_support.hpp"
#include "screwdem/io/json.hpp"
#include "screwdem/scene/load_case.hpp"
#include "screwdem/sim/run_summary.hpp"

namespace screwdem::sim {

namespace fs = std::filesystem;

double rotation_period(const scene::Scene& sc) {
    for (const auto& m : sc.meshes)
        if (m.motion == scene::MeshWallSpec::Motion::rotate && m.angular_velocity != 0)
            return 2 * pi / std::fabs(m.angular_velocity);
    return 0.0;
}

namespace {

bool has_dataset(hid_t file, const std::string& path) { return H5Lexists(file, path.c_str(), H5P_DEFAULT) > 0; }

}  // namespace

RecomputedFeedRate recompute_feed_rate(const std::string& run_dir) {
    const fs::path dir(run_dir), h5 = dir / "run.h5", toml = dir / "case.toml";
    for (const fs::path& p : {h5, toml})
        if (!fs::exists(p))
            throw InputError({p.string()}, "", "the run folder has no " + p.filename().string(),
                             "give the output folder of a finished `screwdem run` (it holds run.h5 and case.toml)");
    const scene::Scene sc = scene::load_case(toml.string());
    if (sc.outlets.empty())
        throw InputError({toml.string()}, "outlet", "the case has no [[outlet]]: there is no discharge to summarise",
                         "summarize a run of a case with an outlet");
    io::h5::quiet_errors();
    const io::h5::Handle file(H5Fopen(h5.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), "open " + h5.string());
    RecomputedFeedRate r;
    r.rotation_period = rotation_period(sc);

    // Committed rows of the removal table (a killed run may leave uncommitted ones after them).
    std::vector<double> times, masses;
    if (has_dataset(file.get(), "outlet") && has_dataset(file.get(), "outlet/removed")) {
        std::vector<hsize_t> dims;
        const std::vector<double> rows = io::h5::read_all<double>(file.get(), "outlet/removed", &dims);
        const io::h5::Handle set(H5Dopen2(file.get(), "outlet/removed", H5P_DEFAULT), "open outlet/removed");
        const std::size_t cols = dims.size() == 2 ? static_cast<std::size_t>(dims[1]) : 0;
        if (cols < 11)
            throw InputError({h5.string()}, "",
                             "/outlet/removed has " + std::to_string(cols) +
                                 " columns, not the 11 (time, id, mass, ..., outlet) screwdem writes",
                             "give the run folder of a screwdem run");
        const auto committed = static_cast<std::size_t>(
            io::h5::read_int_attribute(set.get(), "rows", static_cast<std::int64_t>(dims[0])));
        for (std::size_t i = 0; i < committed && i < dims[0]; ++i) {
            const double* row = rows.data() + i * cols;
            if (row[10] < 0) continue;  // lost through the domain's faces: not feed
            times.push_back(row[0]);
            masses.push_back(row[2]);
        }
    }
    const std::vector<double> t = io::h5::read_all<double>(file.get(), "timeseries/time");
    measure::FeedRateOptions fo;
    fo.start_up = sc.output.startup_time > 0 ? measure::FeedRateOptions::StartUp::given
                                             : measure::FeedRateOptions::StartUp::detect;
    fo.start_time = sc.output.startup_time;
    fo.origin = 0.0;
    fo.end_time = t.empty() ? 0.0 : t.back();
    fo.rotation_period = r.rotation_period;
    if (r.rotation_period == 0) fo.windows_in_seconds = {0.01, 0.05, 0.1};
    if (has_dataset(file.get(), "timeseries/holdup_barrel_mass")) {
        fo.holdup.times = t;
        fo.holdup.mass = io::h5::read_all<double>(file.get(), "timeseries/holdup_barrel_mass");
        fo.holdup.times.resize(std::min(fo.holdup.times.size(), fo.holdup.mass.size()));
        if (has_dataset(file.get(), "timeseries/mass_present")) {
            fo.feeder_holdup.times = t;
            fo.feeder_holdup.mass = io::h5::read_all<double>(file.get(), "timeseries/mass_present");
            fo.feeder_holdup.times.resize(std::min(fo.feeder_holdup.times.size(), fo.feeder_holdup.mass.size()));
        }
    }
    r.summary = measure::summarize_feed_rate(times, masses, fo);
    return r;
}

int run_summarize_command(const std::string& run_dir, const std::string& json_path, std::ostream& out) {
    const RecomputedFeedRate r = recompute_feed_rate(run_dir);
    for (const auto& [k, v] : r.summary.key_values()) {
        char b[64];
        std::snprintf(b, sizeof b, "%.10g", v);
        out << k << "=" << b << "\n";
    }
    for (const auto& [k, v] : r.summary.text_values()) out << k << "=" << v << "\n";
    if (!json_path.empty()) io::write_json_file(json_path, feed_rate_json(r.summary, r.rotation_period));
    return 0;
}

}  // namespace screwdem::sim
