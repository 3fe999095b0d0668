#include "screwdem/io/run_file.hpp"

#include <cstdio>
#include <stdexcept>

#include "run_file_impl.hpp"
#include "snapshot_extras.hpp"

namespace screwdem::io {

static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 arrays are written as N×3 doubles");

namespace detail {

std::string frame_name(std::size_t k) {
    char buf[16];
    std::snprintf(buf, sizeof buf, "%06zu", k);
    return buf;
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
    cfg.incr_mode = H5C_incr__off;  // required by the library when evictions are disabled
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

}  // namespace detail

using namespace detail;

namespace {

std::string join(const std::vector<SeriesColumn>& cols, bool units) {
    std::string s;
    for (std::size_t i = 0; i < cols.size(); ++i) s += (i ? "," : "") + (units ? cols[i].units : cols[i].name);
    return s;
}

const double* as_doubles(const std::vector<Vec3>& v) { return reinterpret_cast<const double*>(v.data()); }

void write_attribute(hid_t obj, const Attribute& a) {
    std::visit([&](const auto& v) { h5::write_attribute(obj, a.name, v); }, a.value);
}

}  // namespace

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
                                              growing_group_gcpl(kill_safe).get(), H5P_DEFAULT),
                                   "create /snapshots");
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
            if (c.name == s.name)
                throw std::invalid_argument("RunFile: extra series '" + c.name + "' is a standard one");
        if (h5::exists(ts.get(), c.name)) throw std::invalid_argument("RunFile: extra series '" + c.name + "' twice");
        auto d = h5::AppendableDataset::create<double>(ts.get(), c.name, 0, chunk);
        h5::write_attribute(d.id(), "units", c.units);
        m.series.push_back(std::move(d));
        m.extra.push_back(c);
    }
    m.flush();
    m.write_xdmf();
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
        throw std::invalid_argument("RunFile::append_sample: " + std::to_string(extras.size()) + " extra values for " +
                                    std::to_string(m.extra.size()) + " registered columns");
    m.ensure_space(0.0);
    const std::int64_t step = static_cast<std::int64_t>(s.step);
    const std::int64_t contacts = static_cast<std::int64_t>(s.contact_count);
    const std::int64_t present = static_cast<std::int64_t>(s.particles_present);
    const void* row[] = {&s.time,           &step,     &s.kinetic_energy,    &s.rotational_energy,
                         &s.elastic_energy, &contacts, &s.max_overlap_ratio, &present};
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

void RunFile::write_dataset(const std::string& path, const std::vector<std::size_t>& dims, std::span<const double> data,
                            const std::vector<Attribute>& attributes) {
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
    h5::write_dataset(g.get(), "triangles", {triangles.size(), 3},
                      reinterpret_cast<const std::uint32_t*>(triangles.data()));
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
