#include <gtest/gtest.h>

#include "test_dirs.hpp"

#include <unistd.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "h5_read.hpp"
#include "screwdem/io/run_file.hpp"
#include "xml_check.hpp"

using namespace screwdem;
using namespace screwdem::io;

namespace {

std::string slurp(const std::filesystem::path& p) {
    std::ifstream in(p);
    std::stringstream ss;
    ss << in.rdbuf();
    return ss.str();
}

/// Particles whose values are simple functions of (snapshot k, particle i), checked on read-back.
particles::ParticleStore make_particles(std::size_t n, int k) {
    particles::ParticleStore p;
    for (std::size_t i = 0; i < n; ++i) {
        const double x = static_cast<double>(i);
        p.add(100 + i, {x, 2 * x + k, -x}, {0.5 * k, x, 1.0}, {k + 0.25, 0, -x}, 1e-3 * (1 + i % 2), 2500,
              static_cast<std::uint32_t>(i % 3));
    }
    return p;
}

}  // namespace

TEST(RunFile, SnapshotsTimeSeriesTablesAndDatasetsRoundTrip) {
    const auto dir = fresh_dir("runfile");
    {
        RunFileOptions opt;
        opt.extra_series = {{"wall_force_z", "N"}, {"removed_mass", "kg"}};
        opt.chunk_rows = 4;  // several chunks for 10 rows
        RunFile run(dir.string(), opt);
        EXPECT_EQ(run.extra_column("removed_mass"), 1u);
        EXPECT_THROW(run.extra_column("nope"), std::out_of_range);
        for (int k = 0; k < 3; ++k) run.append_snapshot(0.01 * k, 100u * k, make_particles(5 + k, k));
        for (int r = 0; r < 10; ++r) {
            TimeSample s;
            s.time = 1e-3 * r;
            s.step = 10u * r;
            s.kinetic_energy = 1.0 / (r + 1);
            s.rotational_energy = 0.5 * r;
            s.elastic_energy = r * r;
            s.contact_count = 3u * r;
            s.max_overlap_ratio = 0.01 * r;
            s.particles_present = 1000u + r;
            const double extras[] = {-9.81 * r, 1e-6 * r};
            run.append_sample(s, extras);
        }
        EXPECT_THROW(run.append_sample(TimeSample{}, {}), std::invalid_argument);
        const std::vector<SeriesColumn> cols = {{"time", "s"}, {"id", "1"}, {"mass", "kg"}};
        run.append_table_rows("/outlet/removed", cols, std::vector<double>{0.1, 7, 1e-4, 0.2, 9, 2e-4});
        run.append_table_rows("/outlet/removed", cols, std::vector<double>{0.3, 11, 3e-4});
        run.append_table_rows("/outlet/flow", {{"mass_rate", "kg/s"}}, std::vector<double>{1, 2, 3});
        run.write_dataset("/cg/density", {2, 3}, std::vector<double>{1, 2, 3, 4, 5, 6},
                          {{"units", std::string("kg/m^3")}, {"width", 0.002}, {"origin", std::vector<double>{0, 0, 0}}});
        run.write_dataset("/cg/density", {3}, std::vector<double>{7, 8, 9}, {{"units", std::string("kg/m^3")}});
        run.set_root_attribute({"case_hash", std::string("abc123")});
        EXPECT_EQ(run.snapshot_count(), 3u);
        EXPECT_EQ(run.sample_count(), 10u);
    }
    const hid_t f = h5read::open((dir / "run.h5").string());
    ASSERT_GE(f, 0);
    // Snapshots: attributes and every dataset with the values that went in.
    for (int k = 0; k < 3; ++k) {
        char name[32];
        std::snprintf(name, sizeof name, "/snapshots/%06d", k);
        const std::string g = name;
        EXPECT_EQ(h5read::attr_double(f, g, "time"), 0.01 * k);
        EXPECT_EQ(h5read::attr_double(f, g, "step"), 100.0 * k);
        const std::size_t n = 5 + k;
        const auto pos = h5read::dataset(f, g + "/position");
        ASSERT_TRUE(pos.ok);
        ASSERT_EQ(pos.dims, (std::vector<hsize_t>{n, 3}));
        const auto vel = h5read::dataset(f, g + "/velocity");
        const auto w = h5read::dataset(f, g + "/angular_velocity");
        const auto rad = h5read::dataset(f, g + "/radius");
        const auto mat = h5read::dataset(f, g + "/material");
        const auto ids = h5read::dataset_u64(f, g + "/id");
        ASSERT_EQ(ids.size(), n);
        for (std::size_t i = 0; i < n; ++i) {
            const double x = static_cast<double>(i);
            EXPECT_EQ(ids[i], 100 + i);
            EXPECT_EQ(pos.values[3 * i + 1], 2 * x + k);
            EXPECT_EQ(pos.values[3 * i + 2], -x);
            EXPECT_EQ(vel.values[3 * i + 0], 0.5 * k);
            EXPECT_EQ(w.values[3 * i + 0], k + 0.25);
            EXPECT_EQ(rad.values[i], 1e-3 * (1 + i % 2));
            EXPECT_EQ(mat.values[i], static_cast<double>(i % 3));
        }
        EXPECT_EQ(h5read::attr_string(f, g + "/velocity", "units"), "m/s");
        EXPECT_EQ(h5read::attr_string(f, g + "/angular_velocity", "units"), "rad/s");
    }
    // Time series: one dataset per column, 10 rows, units attribute.
    const auto t = h5read::dataset(f, "/timeseries/time");
    const auto ke = h5read::dataset(f, "/timeseries/kinetic_energy");
    const auto el = h5read::dataset(f, "/timeseries/elastic_energy");
    const auto cc = h5read::dataset(f, "/timeseries/contact_count");
    const auto wf = h5read::dataset(f, "/timeseries/wall_force_z");
    const auto rm = h5read::dataset(f, "/timeseries/removed_mass");
    ASSERT_EQ(t.values.size(), 10u);
    for (int r = 0; r < 10; ++r) {
        EXPECT_EQ(t.values[r], 1e-3 * r);
        EXPECT_EQ(ke.values[r], 1.0 / (r + 1));
        EXPECT_EQ(el.values[r], r * r);
        EXPECT_EQ(cc.values[r], 3.0 * r);
        EXPECT_EQ(wf.values[r], -9.81 * r);
        EXPECT_EQ(rm.values[r], 1e-6 * r);
    }
    for (const char* s : {"time", "step", "kinetic_energy", "rotational_energy", "elastic_energy", "contact_count",
                          "max_overlap_ratio", "particles_present", "wall_force_z", "removed_mass"})
        EXPECT_EQ(h5read::dataset(f, std::string("/timeseries/") + s).values.size(), 10u) << s;
    EXPECT_EQ(h5read::attr_string(f, "/timeseries/kinetic_energy", "units"), "J");
    EXPECT_EQ(h5read::attr_string(f, "/timeseries/wall_force_z", "units"), "N");
    // Tables: 2-D with column names, 1-D for one column.
    const auto removed = h5read::dataset(f, "/outlet/removed");
    EXPECT_EQ(removed.dims, (std::vector<hsize_t>{3, 3}));
    EXPECT_EQ(removed.values, (std::vector<double>{0.1, 7, 1e-4, 0.2, 9, 2e-4, 0.3, 11, 3e-4}));
    EXPECT_EQ(h5read::attr_string(f, "/outlet/removed", "columns"), "time,id,mass");
    EXPECT_EQ(h5read::attr_string(f, "/outlet/removed", "units"), "s,1,kg");
    EXPECT_EQ(h5read::dataset(f, "/outlet/flow").dims, (std::vector<hsize_t>{3}));
    // The replaced dataset holds the second version only.
    const auto cg = h5read::dataset(f, "/cg/density");
    EXPECT_EQ(cg.values, (std::vector<double>{7, 8, 9}));
    EXPECT_EQ(h5read::attr_string(f, "/cg/density", "units"), "kg/m^3");
    EXPECT_EQ(h5read::attr_string(f, "/", "case_hash"), "abc123");
    // Commit counters (docs/output.md, "Flushing"): readers use these, not the dataset lengths.
    EXPECT_EQ(h5read::attr_double(f, "/timeseries", "rows"), 10.0);
    EXPECT_EQ(h5read::attr_double(f, "/snapshots", "count"), 3.0);
    EXPECT_EQ(h5read::attr_double(f, "/outlet/removed", "rows"), 3.0);
    EXPECT_EQ(h5read::attr_double(f, "/cg/density", "complete"), 1.0);
    H5Fclose(f);
    std::filesystem::remove_all(dir);
}

TEST(RunFile, XdmfIsWellFormedAndReferencesExistingDatasets) {
    const auto dir = fresh_dir("xdmf");
    RunFile run(dir.string());
    // A static wall at t = 0, a moving one with two frames, three particle snapshots.
    run.add_mesh_frame("floor", 0.0, {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {1, 1, 0}}, {{{0, 1, 2}}, {{1, 3, 2}}});
    run.append_snapshot(0.0, 0, make_particles(4, 0));
    run.add_mesh_frame("paddle", 0.0, {{0, 0, 1}, {1, 0, 1}, {0, 1, 1}}, {{{0, 1, 2}}});
    run.append_snapshot(0.5, 50, make_particles(6, 1));
    run.add_mesh_frame("paddle", 0.75, {{0, 0, 2}, {1, 0, 2}, {0, 1, 2}}, {{{0, 1, 2}}});
    run.append_snapshot(1.0, 100, make_particles(7, 2));
    EXPECT_THROW(run.add_mesh_frame("bad", 1.0, {{0, 0, 0}}, {{{0, 1, 2}}}), std::invalid_argument);
    // The run is still open: the XML must already be complete and valid.
    const auto xml = xmlcheck::parse(slurp(dir / "run.xmf"));
    ASSERT_TRUE(xml.well_formed) << xml.error;

    std::vector<double> times;
    int particle_grids = 0, floor_grids = 0, paddle_grids = 0, data_items = 0;
    const hid_t f = h5read::open((dir / "run.h5").string());
    ASSERT_GE(f, 0);
    for (const auto& e : xml.elements) {
        if (e.name == "Time") times.push_back(std::stod(e.attributes.at("Value")));
        if (e.name == "Grid" && e.attributes.count("Name")) {
            particle_grids += e.attributes.at("Name") == "particles";
            floor_grids += e.attributes.at("Name") == "floor";
            paddle_grids += e.attributes.at("Name") == "paddle";
        }
        if (e.name != "DataItem") continue;
        ++data_items;
        // "run.h5:/path" must name a dataset of the stated dimensions.
        ASSERT_EQ(e.text.rfind("run.h5:", 0), 0u) << e.text;
        const auto d = h5read::dataset(f, e.text.substr(7));
        ASSERT_TRUE(d.ok) << e.text;
        std::string dims;
        for (std::size_t i = 0; i < d.dims.size(); ++i) dims += (i ? " " : "") + std::to_string(d.dims[i]);
        if (d.dims.size() == 2 && d.dims[1] == 1) dims = std::to_string(d.dims[0]);
        EXPECT_EQ(e.attributes.at("Dimensions"), dims) << e.text;
    }
    H5Fclose(f);
    // Time levels are the union of snapshot and mesh-frame times; the walls are held between frames.
    EXPECT_EQ(times, (std::vector<double>{0.0, 0.5, 0.75, 1.0}));
    EXPECT_EQ(particle_grids, 4);  // the 0.5 s snapshot is shown again at 0.75 s
    EXPECT_EQ(floor_grids, 4);     // the static floor appears at every level
    EXPECT_EQ(paddle_grids, 4);
    // Each particle grid: geometry + 5 attributes; each mesh grid: topology + geometry.
    EXPECT_EQ(data_items, 4 * 6 + 4 * 2 + 4 * 2);
    std::filesystem::remove_all(dir);
}

TEST(RunFile, EmptySnapshotIsValid) {
    const auto dir = fresh_dir("empty_snapshot");
    {
        RunFile run(dir.string());
        run.append_snapshot(0.0, 0, particles::ParticleStore{});
    }
    const hid_t f = h5read::open((dir / "run.h5").string());
    ASSERT_GE(f, 0);
    const auto pos = h5read::dataset(f, "/snapshots/000000/position");
    EXPECT_TRUE(pos.ok);
    EXPECT_EQ(pos.dims, (std::vector<hsize_t>{0, 3}));
    H5Fclose(f);
    EXPECT_TRUE(xmlcheck::parse(slurp(dir / "run.xmf")).well_formed);
    std::filesystem::remove_all(dir);
}
