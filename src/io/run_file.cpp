#include "screwdem/io/run_file.hpp"

#include <sys/statvfs.h>

#include <cstdio>
#include <map>
#include <stdexcept>

#include "screwdem/core/error.hpp"
#include "screwdem/io/atomic_file.hpp"
#include "screwdem/io/hdf5_support.hpp"
#include "screwdem/io/xdmf.hpp"
#include "snapshot_extras.hpp"

namespace screwdem::io {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are written as N×3 doubles");

namespace {

std::string frame_name(std::size_t k) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%06zu", k);
    return buf;
}

std::string join(const std::vector<SeriesColumn>& cols, bool units) {
    std::string s;
    for (std::size_t i = 0; i < cols.size(); ++i) s += (i ? "," : "") + (units ? cols[i].units : cols[i].name);
    return s;
}

/// File-access properties that make the on-disk file change only inside H5Fflush: with evictions
/// disabled the metadata cache never writes a dirty entry on its own, so between two flushes the
/// file holds exactly the state of the last flush (new raw data lands only in unreferenced space).
h5::Handle make_fapl(bool kill_safe) {
    h5::Handle fapl(H5Pcreate(H5P_FILE_ACCESS), "fapl");
    if (!kill_safe) return fapl;
    H5AC_cache_config_t cfg;
    cfg.version = H5AC__CURR_CACHE_CONFIG_VERSION;
    h5::check(H5Pget_mdc_config(fapl.get(), &cfg), "get mdc config");
    cfg.evictions_enabled = false;
    cfg.incr_mode = H5C_incr__off;         // required by the library when evictions are disabled
    cfg.flash_incr_mode = H5C_flash_incr__off;
    cfg.decr_mode = H5C_decr__off;
    h5::check(H5Pset_mdc_config(fapl.get(), &cfg), "set mdc config");
    return fapl;
}

/// File-creation properties against two failure modes of a kill inside H5Fflush (kill test):
/// (a) space that the last flushed state still references (an old heap block, a split node) must
///     not be reused before the next flush: no free-space tracking or aggregation at all;
/// (b) an in-place updated group index may point to a new node (a split symbol-table node, a
///     relocated local heap) beyond the end-of-allocation that the superblock on disk records, if
///     the kill falls before the superblock is rewritten in the same flush ("addr overflow" on
///     reading, seen for an older snapshot). Large symbol-table nodes (2 × 64 links instead of
///     2 × 4) make splits 16 times rarer; the heap of /snapshots is pre-sized (snapshot_gcpl).
h5::Handle make_fcpl(bool kill_safe) {
    h5::Handle fcpl(H5Pcreate(H5P_FILE_CREATE), "fcpl");
    if (!kill_safe) return fcpl;
    h5::check(H5Pset_file_space_strategy(fcpl.get(), H5F_FSPACE_STRATEGY_NONE, 0, 1), "fs strategy");
    h5::check(H5Pset_sym_k(fcpl.get(), 16, 64), "sym_k");
    return fcpl;
}

/// Group-creation properties of the growing groups (/snapshots, /meshes/<name>): a local heap
/// for the link names of 8192 frames ("NNNNNN" + padding = 8 bytes), so it is never relocated.
h5::Handle growing_group_gcpl(bool kill_safe) {
    h5::Handle gcpl(H5Pcreate(H5P_GROUP_CREATE), "gcpl");
    if (kill_safe) h5::check(H5Pset_local_heap_size_hint(gcpl.get(), 8192 * 8), "heap size hint");
    return gcpl;
}

/// The standard time series: name, unit, integer-valued.
struct Std {
    const char* name;
    const char* units;
    bool integer;
};
constexpr Std standard[] = {
    {"time", "s", false},           {"step", "1", true},           {"kinetic_energy", "J", false},
    {"rotational_energy", "J", false}, {"elastic_energy", "J", false}, {"contact_count", "1", true},
    {"max_overlap_ratio", "1", false}, {"particles_present", "1", true}};

/// XDMF grid of the snapshot group `group` holding n particles.
XdmfGrid particle_grid(const std::string& group, std::size_t n) {
    XdmfGrid grid;
    grid.name = "particles";
    grid.points = n;
    grid.geometry_path = group + "/position";
    grid.arrays = {{"id", group + "/id", 1, "UInt", 8, false},
                   {"velocity", group + "/velocity", 3, "Float", 8, false},
                   {"angular_velocity", group + "/angular_velocity", 3, "Float", 8, false},
                   {"radius", group + "/radius", 1, "Float", 8, false},
                   {"material", group + "/material", 1, "UInt", 4, false}};
    return grid;
}

/// XDMF grid of the mesh frame group `group`.
XdmfGrid mesh_grid(const std::string& name, const std::string& group, std::size_t vertices, std::size_t triangles) {
    XdmfGrid grid;
    grid.name = name;
    grid.triangles = true;
    grid.points = vertices;
    grid.cells = triangles;
    grid.geometry_path = group + "/vertices";
    grid.topology_path = group + "/triangles";
    return grid;
}

const double* as_doubles(const std::vector<Vec3>& v) { return reinterpret_cast<const double*>(v.data()); }

void write_attribute(hid_t obj, const Attribute& a) {
    std::visit([&](const auto& v) { h5::write_attribute(obj, a.name, v); }, a.value);
}

}  // namespace

struct RunFile::Impl {
    std::string folder, h5_path, xdmf_path;
    RunFileOptions options;
    h5::Handle file;
    // Standard time series in a fixed order, then the extras.
    std::vector<h5::AppendableDataset> series;
    std::vector<SeriesColumn> extra;
    std::map<std::string, std::pair<h5::AppendableDataset, std::vector<SeriesColumn>>> tables;
    std::map<std::string, std::size_t> mesh_frames;
    std::size_t snapshots = 0, samples = 0;
    XdmfSeries xdmf;

    h5::Handle snapshots_group, series_group;
    std::size_t objects_since_open = 0;

    /// Closes and reopens the file. With evictions disabled the metadata cache holds every object
    /// touched since the file was opened, and each H5Fflush walks the whole cache: measured 1.3 ms
    /// per snapshot commit after 500 snapshots but 32 ms after 2000, and ~43 kB of memory per
    /// snapshot. Reopening at a committed (fully flushed) state empties the cache and bounds both.
    void reopen() {
        series.clear();
        for (auto& [path, t] : tables) t.first = h5::AppendableDataset();
        snapshots_group.reset();
        series_group.reset();
        file.reset();
        h5::Handle fapl = make_fapl(options.kill_safe);
        file = h5::Handle(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, fapl.get()), "reopen " + h5_path);
        snapshots_group = h5::Handle(H5Gopen2(file.get(), "/snapshots", H5P_DEFAULT), "open /snapshots");
        series_group = h5::Handle(H5Gopen2(file.get(), "/timeseries", H5P_DEFAULT), "open /timeseries");
        for (const Std& s : standard) series.push_back(h5::AppendableDataset::open(series_group.get(), s.name));
        for (const SeriesColumn& c : extra) series.push_back(h5::AppendableDataset::open(series_group.get(), c.name));
        for (auto& [path, t] : tables) t.first = h5::AppendableDataset::open(file.get(), path);
        objects_since_open = 0;
    }
    /// Counts created objects and reopens the file when the cache has grown (call after a commit).
    void created(std::size_t objects) {
        objects_since_open += objects;
        if (objects_since_open >= reopen_after_objects) reopen();
    }
    static constexpr std::size_t reopen_after_objects = 256;  // ≈ 36 snapshots; measured optimum 70–256

    void flush() { h5::check(H5Fflush(file.get(), H5F_SCOPE_GLOBAL), "flush " + h5_path); }
    /// Two-phase commit: flush the new data, then advance the counter attribute `name` of `obj`
    /// and flush again. A kill inside the first flush can leave some new objects or rows on disk
    /// and others not, but the counter still names only data that was completely flushed before.
    void commit(hid_t obj, const char* name, std::int64_t value) {
        flush();
        h5::write_attribute(obj, name, value);
        flush();
    }
    void resume();
    void resume_table(const std::string& path);
    /// Removes the link `path` to an uncommitted object, without opening it. Unlinking reads the
    /// object's header, which a write that failed half way or a kill may have left beyond the end
    /// of the file: then the link is moved aside to "<path>.uncommitted<k>" (readers follow the
    /// commit counters, not the links), and if that fails too the restart is refused with the
    /// way out (ensure_space() keeps a full disk from getting here).
    void discard_link(const std::string& path) {
        if (H5Ldelete(file.get(), path.c_str(), H5P_DEFAULT) >= 0) return;
        for (int k = 0; k < 1000; ++k) {
            const std::string aside = path + ".uncommitted" + std::to_string(k);
            if (h5::exists(file.get(), aside)) continue;
            if (H5Lmove(file.get(), path.c_str(), file.get(), aside.c_str(), H5P_DEFAULT, H5P_DEFAULT) >= 0) return;
            break;
        }
        throw InputError({h5_path}, "--restart",
                         "run.h5 cannot be continued: " + path + " was left incomplete by a write that failed (disk full) "
                         "or was killed, and can be neither opened nor removed",
                         "continue into another folder (--restart DIR --out NEW_DIR): the new run.h5 starts at the "
                         "checkpoint, the old one keeps everything before it");
    }

    void require_open() const {
        if (!file.valid()) throw std::logic_error("RunFile: " + h5_path + " is closed");
    }
    /// Refuses an append that would not fit on the file system, before anything is written: an
    /// HDF5 flush that fails half way (disk full) can leave the group index pointing at objects
    /// past the recorded end of the file, which can then be neither opened nor unlinked, and a
    /// restart could not continue the file. `bytes`: the data of the append; the margin covers
    /// the metadata of the flush and a new chunk of every time series.
    void ensure_space(double bytes) const {
        struct statvfs fs_info;
        if (::statvfs(folder.c_str(), &fs_info) != 0) return;  // unknown: let the write report it
        const double free_bytes = static_cast<double>(fs_info.f_bavail) * static_cast<double>(fs_info.f_frsize);
        const double margin = 65536.0 + 8.0 * static_cast<double>(options.chunk_rows) * static_cast<double>(series.size());
        if (free_bytes >= bytes + margin) return;
        char what[200];
        std::snprintf(what, sizeof what, " (%.0f bytes free, the next write needs about %.0f)", free_bytes, bytes + margin);
        throw OutputError("cannot write '" + h5_path + "': no space left on device" + what);
    }
    void write_xdmf() {
        // Not fsync'ed: rewritten after every snapshot, and run.h5 itself is not fsync'ed either.
        if (options.write_xdmf) write_file_atomically(xdmf_path, xdmf.render("run.h5"), false);
    }
};

RunFile::RunFile(const std::string& folder, RunFileOptions options) : impl_(std::make_unique<Impl>()) {
    Impl& m = *impl_;
    m.folder = folder.empty() ? "." : folder;
    m.h5_path = m.folder + "/run.h5";
    m.xdmf_path = m.folder + "/run.xmf";
    m.options = std::move(options);
    if (m.options.chunk_rows == 0) m.options.chunk_rows = 1;
    h5::quiet_errors();
    if (m.options.resume) {
        m.resume();
        return;
    }
    const bool kill_safe = m.options.kill_safe;
    h5::Handle fcpl = make_fcpl(kill_safe), fapl = make_fapl(kill_safe);
    m.file = h5::Handle(H5Fcreate(m.h5_path.c_str(), H5F_ACC_TRUNC, fcpl.get(), fapl.get()), "create " + m.h5_path);
    h5::write_attribute(m.file.get(), "format", std::string("screwdem run file"));
    h5::write_attribute(m.file.get(), "format_version", std::int64_t{1});
    m.snapshots_group = h5::Handle(H5Gcreate2(m.file.get(), "/snapshots", H5P_DEFAULT,
                                              growing_group_gcpl(kill_safe).get(), H5P_DEFAULT), "create /snapshots");
    h5::write_attribute(m.snapshots_group.get(), "count", std::int64_t{0});
    m.series_group = h5::open_or_create_group(m.file.get(), "/timeseries");
    h5::write_attribute(m.series_group.get(), "rows", std::int64_t{0});
    const h5::Handle& ts = m.series_group;

    const hsize_t chunk = m.options.chunk_rows;
    for (const Std& s : standard) {
        auto d = s.integer ? h5::AppendableDataset::create<std::int64_t>(ts.get(), s.name, 0, chunk)
                           : h5::AppendableDataset::create<double>(ts.get(), s.name, 0, chunk);
        h5::write_attribute(d.id(), "units", std::string(s.units));
        m.series.push_back(std::move(d));
    }
    for (const SeriesColumn& c : m.options.extra_series) {
        for (const Std& s : standard)
            if (c.name == s.name) throw std::invalid_argument("RunFile: extra series '" + c.name + "' is a standard one");
        if (h5::exists(ts.get(), c.name)) throw std::invalid_argument("RunFile: extra series '" + c.name + "' twice");
        auto d = h5::AppendableDataset::create<double>(ts.get(), c.name, 0, chunk);
        h5::write_attribute(d.id(), "units", c.units);
        m.series.push_back(std::move(d));
        m.extra.push_back(c);
    }
    m.flush();
    m.write_xdmf();
}

void RunFile::Impl::resume() {
    for (const SeriesColumn& c : options.extra_series) extra.push_back(c);
    reopen();  // opens the file, the groups and every series (throws if one is missing)
    if (h5::read_int_attribute(file.get(), "format_version", -1) != 1)
        throw std::runtime_error("RunFile: " + h5_path + " is not a screwdem run file of format version 1");
    // Time series: committed rows whose step is within the checkpoint (steps never decrease).
    const auto steps = h5::read_all<std::int64_t>(series_group.get(), "step");
    std::size_t keep = std::min<std::size_t>(steps.size(), h5::read_int_attribute(series_group.get(), "rows", 0));
    while (keep > 0 && steps[keep - 1] > static_cast<std::int64_t>(options.resume_step)) --keep;
    for (auto& d : series) d.truncate(keep);
    samples = keep;
    // Snapshots: committed ones within the checkpoint; later or partial groups are unlinked.
    const auto count = static_cast<std::size_t>(h5::read_int_attribute(snapshots_group.get(), "count", 0));
    for (std::size_t k = 0;; ++k) {
        const std::string name = "/snapshots/" + frame_name(k);
        if (!h5::exists(file.get(), name)) break;
        if (k >= count) {  // never committed: possibly incomplete on disk (a kill, a full disk), so not opened
            discard_link(name);
            continue;
        }
        h5::Handle g(H5Gopen2(file.get(), name.c_str(), H5P_DEFAULT), "open " + name);
        const bool kept = k == snapshots && k < count &&
                          h5::read_int_attribute(g.get(), "step", 0) <= static_cast<std::int64_t>(options.resume_step);
        if (kept) {
            std::vector<hsize_t> dims;
            h5::read_all<double>(g.get(), "radius", &dims);
            XdmfGrid grid = particle_grid(name, dims.at(0));
            const detail::ExistingExtras x = detail::existing_extras(file.get(), name);
            detail::add_particle_arrays(grid, name, x.force, x.torque);
            std::vector<XdmfGrid> companions;
            if (x.contacts) companions.push_back(detail::contact_grid(name, x.contact_count));
            xdmf.add_particles(h5::read_double_attribute(g.get(), "time", 0.0), std::move(grid), std::move(companions));
            ++snapshots;
        } else {
            g.reset();
            h5::check(H5Ldelete(file.get(), name.c_str(), H5P_DEFAULT), "unlink " + name);
        }
    }
    // Mesh frames: committed ones up to resume_time.
    if (h5::exists(file.get(), "/meshes")) {
        h5::Handle meshes(H5Gopen2(file.get(), "/meshes", H5P_DEFAULT), "open /meshes");
        H5G_info_t info;
        h5::check(H5Gget_info(meshes.get(), &info), "info /meshes");
        std::vector<std::string> names;
        for (hsize_t i = 0; i < info.nlinks; ++i) {
            const ssize_t len = H5Lget_name_by_idx(meshes.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, nullptr, 0, H5P_DEFAULT);
            std::string n(static_cast<std::size_t>(len), '\0');
            H5Lget_name_by_idx(meshes.get(), ".", H5_INDEX_NAME, H5_ITER_INC, i, n.data(), n.size() + 1, H5P_DEFAULT);
            names.push_back(n);
        }
        for (const std::string& mesh : names) {
            h5::Handle mg(H5Gopen2(meshes.get(), mesh.c_str(), H5P_DEFAULT), "open mesh " + mesh);
            const auto committed = static_cast<std::size_t>(h5::read_int_attribute(mg.get(), "count", 0));
            std::size_t& kept_frames = mesh_frames[mesh];
            for (std::size_t k = 0;; ++k) {
                const std::string path = "/meshes/" + mesh + "/" + frame_name(k);
                if (!h5::exists(file.get(), path)) break;
                if (k >= committed) {
                    discard_link(path);
                    continue;
                }
                h5::Handle g(H5Gopen2(file.get(), path.c_str(), H5P_DEFAULT), "open " + path);
                const double t = h5::read_double_attribute(g.get(), "time", 0.0);
                if (k == kept_frames && k < committed && t <= options.resume_time) {
                    std::vector<hsize_t> v, tri;
                    h5::read_all<double>(g.get(), "vertices", &v);
                    h5::read_all<std::uint32_t>(g.get(), "triangles", &tri);
                    xdmf.add_mesh(t, mesh_grid(mesh, path, v.at(0), tri.at(0)));
                    ++kept_frames;
                } else {
                    g.reset();
                    h5::check(H5Ldelete(file.get(), path.c_str(), H5P_DEFAULT), "unlink " + path);
                }
            }
            h5::write_attribute(mg.get(), "count", static_cast<std::int64_t>(kept_frames));
        }
    }
    h5::write_attribute(snapshots_group.get(), "count", static_cast<std::int64_t>(snapshots));
    commit(series_group.get(), "rows", static_cast<std::int64_t>(samples));
    write_xdmf();
}

void RunFile::Impl::resume_table(const std::string& path) {
    auto d = h5::AppendableDataset::open(file.get(), path);
    std::vector<hsize_t> dims;
    const auto values = h5::read_all<double>(file.get(), path, &dims);
    const std::size_t cols = dims.size() == 2 ? dims[1] : 1;
    std::size_t keep = std::min<std::size_t>(d.rows(), h5::read_int_attribute(d.id(), "rows", 0));
    h5::Handle attr(H5Aopen(d.id(), "columns", H5P_DEFAULT), "columns of " + path);
    h5::Handle type(H5Aget_type(attr.get()), "type");
    std::string names(H5Tget_size(type.get()), '\0');
    h5::check(H5Aread(attr.get(), type.get(), names.data()), "read columns");
    if (names.rfind("time,", 0) == 0 || names.c_str() == std::string("time"))
        while (keep > 0 && values[(keep - 1) * cols] > options.resume_time) --keep;
    d.truncate(keep);
    std::vector<SeriesColumn> columns;
    std::string list = names.c_str();
    for (std::size_t b = 0; b <= list.size();) {
        const std::size_t e = std::min(list.find(',', b), list.size());
        columns.push_back({list.substr(b, e - b), ""});
        b = e + 1;
    }
    tables.emplace(path, std::make_pair(std::move(d), std::move(columns)));
    commit(tables.at(path).first.id(), "rows", static_cast<std::int64_t>(keep));
}

RunFile::~RunFile() {
    if (impl_ && impl_->file.valid()) {
        if (H5Fflush(impl_->file.get(), H5F_SCOPE_GLOBAL) < 0) {
            abandon();  // a write failed (disk full): keep the file at its last completed append
            return;
        }
        impl_->series.clear();
        impl_->tables.clear();
        impl_->snapshots_group.reset();
        impl_->series_group.reset();
        impl_->file.reset();
    }
}
RunFile::RunFile(RunFile&&) noexcept = default;
RunFile& RunFile::operator=(RunFile&&) noexcept = default;

void RunFile::append_snapshot(double time, std::uint64_t step, const particles::ParticleStore& p) {
    append_snapshot(time, step, p, SnapshotExtras{});
}

void RunFile::append_snapshot(double time, std::uint64_t step, const particles::ParticleStore& p,
                              const SnapshotExtras& extras) {
    Impl& m = *impl_;
    m.require_open();
    m.ensure_space(92.0 * static_cast<double>(p.size()) + detail::snapshot_extras_bytes(p.size(), extras) +
                   1024.0 * static_cast<double>(m.snapshots + 1));  // + run.xmf
    const std::string name = "/snapshots/" + frame_name(m.snapshots);
    h5::Handle g = h5::open_or_create_group(m.file.get(), name);
    h5::write_attribute(g.get(), "time", time);
    h5::write_attribute(g.get(), "step", static_cast<std::int64_t>(step));
    const hsize_t n = p.size();
    auto units = [](h5::Handle d, const char* u) { h5::write_attribute(d.get(), "units", std::string(u)); };
    units(h5::write_dataset(g.get(), "id", {n}, p.id.data()), "1");
    units(h5::write_dataset(g.get(), "position", {n, 3}, as_doubles(p.position)), "m");
    units(h5::write_dataset(g.get(), "velocity", {n, 3}, as_doubles(p.velocity)), "m/s");
    units(h5::write_dataset(g.get(), "angular_velocity", {n, 3}, as_doubles(p.angular_velocity)), "rad/s");
    units(h5::write_dataset(g.get(), "radius", {n}, p.radius.data()), "m");
    units(h5::write_dataset(g.get(), "material", {n}, p.material.data()), "1");
    const std::size_t extra_objects = detail::write_snapshot_extras(g.get(), p, extras);
    g.reset();
    ++m.snapshots;
    m.commit(m.snapshots_group.get(), "count", static_cast<std::int64_t>(m.snapshots));
    m.created(7 + extra_objects);

    XdmfGrid grid = particle_grid(name, p.size());
    detail::add_particle_arrays(grid, name, extras.force, extras.torque);
    std::vector<XdmfGrid> companions;
    if (extras.contacts) companions.push_back(detail::contact_grid(name, extras.contacts->size()));
    m.xdmf.add_particles(time, std::move(grid), std::move(companions));
    m.write_xdmf();
}

void RunFile::append_sample(const TimeSample& s, std::span<const double> extras) {
    Impl& m = *impl_;
    m.require_open();
    if (extras.size() != m.extra.size())
        throw std::invalid_argument("RunFile::append_sample: " + std::to_string(extras.size()) +
                                    " extra values for " + std::to_string(m.extra.size()) + " registered columns");
    m.ensure_space(0.0);
    const std::int64_t step = static_cast<std::int64_t>(s.step);
    const std::int64_t contacts = static_cast<std::int64_t>(s.contact_count);
    const std::int64_t present = static_cast<std::int64_t>(s.particles_present);
    const void* row[] = {&s.time, &step, &s.kinetic_energy, &s.rotational_energy, &s.elastic_energy,
                         &contacts, &s.max_overlap_ratio, &present};
    for (std::size_t i = 0; i < 8; ++i) m.series[i].append(row[i], 1);
    for (std::size_t i = 0; i < extras.size(); ++i) m.series[8 + i].append(&extras[i], 1);
    ++m.samples;
    m.commit(m.series_group.get(), "rows", static_cast<std::int64_t>(m.samples));
}

std::size_t RunFile::extra_column(std::string_view name) const {
    for (std::size_t i = 0; i < impl_->extra.size(); ++i)
        if (impl_->extra[i].name == name) return i;
    throw std::out_of_range("RunFile: no extra time series named '" + std::string(name) + "'");
}

void RunFile::append_table_rows(const std::string& path, const std::vector<SeriesColumn>& columns,
                                std::span<const double> rows) {
    Impl& m = *impl_;
    m.require_open();
    if (columns.empty()) throw std::invalid_argument("RunFile::append_table_rows: no columns for " + path);
    if (rows.size() % columns.size() != 0)
        throw std::invalid_argument("RunFile::append_table_rows: " + std::to_string(rows.size()) +
                                    " values is not a whole number of rows of " + std::to_string(columns.size()));
    m.ensure_space(8.0 * static_cast<double>(rows.size() + columns.size() * m.options.chunk_rows));
    auto it = m.tables.find(path);
    if (it == m.tables.end() && m.options.resume && h5::exists(m.file.get(), path)) {
        m.resume_table(path);
        it = m.tables.find(path);
    }
    if (it == m.tables.end()) {
        const hsize_t ncols = columns.size() == 1 ? 0 : columns.size();
        const std::size_t slash = path.rfind('/');
        if (slash != std::string::npos && slash > 0) h5::open_or_create_group(m.file.get(), path.substr(0, slash));
        auto d = h5::AppendableDataset::create<double>(m.file.get(), path, ncols, m.options.chunk_rows);
        h5::write_attribute(d.id(), "columns", join(columns, false));
        h5::write_attribute(d.id(), "units", join(columns, true));
        it = m.tables.emplace(path, std::make_pair(std::move(d), columns)).first;
    } else {
        const auto& known = it->second.second;
        bool same = known.size() == columns.size();
        for (std::size_t i = 0; same && i < known.size(); ++i) same = known[i].name == columns[i].name;
        if (!same) throw std::invalid_argument("RunFile::append_table_rows: columns of " + path + " changed");
    }
    auto& table = it->second.first;
    table.append(rows.data(), rows.size() / columns.size());
    m.commit(table.id(), "rows", static_cast<std::int64_t>(table.rows()));
}

void RunFile::write_dataset(const std::string& path, const std::vector<std::size_t>& dims,
                            std::span<const double> data, const std::vector<Attribute>& attributes) {
    Impl& m = *impl_;
    m.require_open();
    std::size_t n = 1;
    std::vector<hsize_t> hd;
    for (std::size_t d : dims) {
        n *= d;
        hd.push_back(d);
    }
    if (n != data.size())
        throw std::invalid_argument("RunFile::write_dataset: " + path + " has " + std::to_string(data.size()) +
                                    " values for shape of " + std::to_string(n));
    m.ensure_space(8.0 * static_cast<double>(n));
    // Rewriting replaces: a kill during an earlier rewrite can leave the link's object header
    // beyond the end of the file, which cannot be unlinked; discard_link then moves it aside.
    if (h5::exists(m.file.get(), path)) m.discard_link(path);
    h5::Handle d = h5::write_dataset(m.file.get(), path, hd, data.data());
    for (const Attribute& a : attributes) write_attribute(d.get(), a);
    m.commit(d.get(), "complete", 1);
    d.reset();
    m.created(1);
}

void RunFile::set_root_attribute(const Attribute& attribute) {
    impl_->require_open();
    write_attribute(impl_->file.get(), attribute);
    impl_->flush();
}

void RunFile::add_mesh_frame(const std::string& name, double time, const std::vector<Vec3>& vertices,
                             const std::vector<std::array<std::uint32_t, 3>>& triangles) {
    Impl& m = *impl_;
    m.require_open();
    if (name.empty() || name.find('/') != std::string::npos)
        throw std::invalid_argument("RunFile::add_mesh_frame: bad mesh name '" + name + "'");
    for (const auto& t : triangles)
        for (std::uint32_t v : t)
            if (v >= vertices.size())
                throw std::invalid_argument("RunFile::add_mesh_frame: triangle index out of range in " + name);
    if (!h5::exists(m.file.get(), "/meshes/" + name)) {
        h5::Handle meshes = h5::open_or_create_group(m.file.get(), "/meshes");
        h5::Handle created(H5Gcreate2(meshes.get(), name.c_str(), H5P_DEFAULT,
                                      growing_group_gcpl(m.options.kill_safe).get(), H5P_DEFAULT),
                           "create /meshes/" + name);
    }
    m.ensure_space(24.0 * static_cast<double>(vertices.size()) + 12.0 * static_cast<double>(triangles.size()) +
                   1024.0 * static_cast<double>(m.snapshots + 1));
    std::size_t& k = m.mesh_frames[name];
    const std::string path = "/meshes/" + name + "/" + frame_name(k);
    h5::Handle g = h5::open_or_create_group(m.file.get(), path);
    h5::write_attribute(g.get(), "time", time);
    h5::Handle v = h5::write_dataset(g.get(), "vertices", {vertices.size(), 3}, as_doubles(vertices));
    h5::write_attribute(v.get(), "units", std::string("m"));
    h5::write_dataset(g.get(), "triangles", {triangles.size(), 3}, reinterpret_cast<const std::uint32_t*>(triangles.data()));
    g.reset();
    v.reset();
    ++k;
    h5::Handle mesh_group = h5::open_or_create_group(m.file.get(), "/meshes/" + name);
    m.commit(mesh_group.get(), "count", static_cast<std::int64_t>(k));
    mesh_group.reset();
    m.created(3);

    m.xdmf.add_mesh(time, mesh_grid(name, path, vertices.size(), triangles.size()));
    m.write_xdmf();
}

void RunFile::add_mesh_frame(const TriangleMesh& mesh, double time) {
    add_mesh_frame(mesh.name, time, mesh.vertices, mesh.triangles);
}

std::size_t RunFile::snapshot_count() const { return impl_->snapshots; }
std::size_t RunFile::sample_count() const { return impl_->samples; }
const std::string& RunFile::h5_path() const { return impl_->h5_path; }
const std::string& RunFile::xdmf_path() const { return impl_->xdmf_path; }

namespace {
bool abandoned_flag = false;
}  // namespace

void RunFile::abandon() {
    Impl& m = *impl_;
    abandoned_flag = true;
    if (!m.file.valid()) return;
    for (auto& d : m.series) d.release();
    for (auto& [path, t] : m.tables) t.first.release();
    m.series.clear();
    m.tables.clear();
    m.snapshots_group.release();
    m.series_group.release();
    m.file.release();
    abandoned_flag = true;
}

bool RunFile::abandoned_any() { return abandoned_flag; }

void RunFile::close() {
    Impl& m = *impl_;
    m.require_open();
    m.flush();
    m.series.clear();
    m.tables.clear();
    m.snapshots_group.reset();
    m.series_group.reset();
    m.file.reset();
}

}  // namespace screwdem::io
