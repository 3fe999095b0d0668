/// \file
/// Continuing run.h5 at a checkpoint (RunFileOptions::resume): what was committed up to the
/// checkpoint's step and time is kept, later or uncommitted rows, snapshots and mesh frames go.

#include <algorithm>
#include <string>
#include <vector>

#include "run_file_impl.hpp"
#include "snapshot_extras.hpp"

namespace screwdem::io {

using namespace detail;

void RunFile::Impl::resume() {
    for (const SeriesColumn& c : options.extra_series) extra.push_back(c);
    reopen();  // opens the file, the groups and every series (throws if one is missing)
    if (h5::read_int_attribute(file.get(), "format_version", -1) != 1)
        throw std::runtime_error("RunFile: " + h5_path + " is not a screwdem run file of format version 1");
    resume_series();
    resume_snapshots();
    resume_meshes();
    h5::write_attribute(snapshots_group.get(), "count", static_cast<std::int64_t>(snapshots));
    commit(series_group.get(), "rows", static_cast<std::int64_t>(samples));
    write_xdmf();
}

void RunFile::Impl::resume_series() {
    // Time series: committed rows whose step is within the checkpoint (steps never decrease).
    const auto steps = h5::read_all<std::int64_t>(series_group.get(), "step");
    std::size_t keep = std::min<std::size_t>(steps.size(), h5::read_int_attribute(series_group.get(), "rows", 0));
    while (keep > 0 && steps[keep - 1] > static_cast<std::int64_t>(options.resume_step)) --keep;
    for (auto& d : series) d.truncate(keep);
    samples = keep;
}

void RunFile::Impl::resume_snapshots() {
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
}

void RunFile::Impl::resume_meshes() {
    // Mesh frames: committed ones up to resume_time.
    if (!h5::exists(file.get(), "/meshes")) return;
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
    for (const std::string& mesh : names) resume_mesh(meshes.get(), mesh);
}

void RunFile::Impl::resume_mesh(hid_t meshes, const std::string& mesh) {
    h5::Handle mg(H5Gopen2(meshes, mesh.c_str(), H5P_DEFAULT), "open mesh " + mesh);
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

}  // namespace screwdem::io
