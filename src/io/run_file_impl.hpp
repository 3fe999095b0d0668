#pragma once
/// \file
/// The inside of RunFile, private to the io module: the layout helpers of run.h5 and
/// RunFile::Impl, shared by src/io/run_file.cpp (creating and appending) and
/// src/io/run_file_resume.cpp (continuing a file at a checkpoint).

#include <sys/statvfs.h>

#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/io/atomic_file.hpp"
#include "screwdem/io/hdf5_support.hpp"
#include "screwdem/io/run_file.hpp"
#include "screwdem/io/xdmf.hpp"

namespace screwdem::io {

namespace detail {

/// The name of frame k in a growing group: six digits ("000042").
std::string frame_name(std::size_t k);
/// File-access properties that keep the file on disk unchanged between flushes (run_file.cpp).
h5::Handle make_fapl(bool kill_safe);
/// File-creation properties against a kill inside H5Fflush (run_file.cpp).
h5::Handle make_fcpl(bool kill_safe);
/// Group-creation properties of the growing groups (/snapshots, /meshes/<name>).
h5::Handle growing_group_gcpl(bool kill_safe);
/// XDMF grid of the snapshot group `group` holding n particles.
XdmfGrid particle_grid(const std::string& group, std::size_t n);
/// XDMF grid of the mesh frame group `group`.
XdmfGrid mesh_grid(const std::string& name, const std::string& group, std::size_t vertices, std::size_t triangles);

/// The standard time series: name, unit, integer-valued.
struct Std {
    const char* name;
    const char* units;
    bool integer;
};
inline constexpr Std standard[] = {{"time", "s", false},
                                   {"step", "1", true},
                                   {"kinetic_energy", "J", false},
                                   {"rotational_energy", "J", false},
                                   {"elastic_energy", "J", false},
                                   {"contact_count", "1", true},
                                   {"max_overlap_ratio", "1", false},
                                   {"particles_present", "1", true}};

}  // namespace detail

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
        h5::Handle fapl = detail::make_fapl(options.kill_safe);
        file = h5::Handle(H5Fopen(h5_path.c_str(), H5F_ACC_RDWR, fapl.get()), "reopen " + h5_path);
        snapshots_group = h5::Handle(H5Gopen2(file.get(), "/snapshots", H5P_DEFAULT), "open /snapshots");
        series_group = h5::Handle(H5Gopen2(file.get(), "/timeseries", H5P_DEFAULT), "open /timeseries");
        for (const detail::Std& s : detail::standard)
            series.push_back(h5::AppendableDataset::open(series_group.get(), s.name));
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
    /// Continues the file at the checkpoint of options.resume_step / resume_time
    /// (run_file_resume.cpp): time series, then snapshots, then mesh frames.
    void resume();
    void resume_series();
    void resume_snapshots();
    void resume_meshes();
    void resume_mesh(hid_t meshes, const std::string& mesh);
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
                         "run.h5 cannot be continued: " + path +
                             " was left incomplete by a write that failed (disk full) "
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
        const double margin = 65536.0 +
                              8.0 * static_cast<double>(options.chunk_rows) * static_cast<double>(series.size());
        if (free_bytes >= bytes + margin) return;
        char what[200];
        std::snprintf(what, sizeof what, " (%.0f bytes free, the next write needs about %.0f)", free_bytes,
                      bytes + margin);
        throw OutputError("cannot write '" + h5_path + "': no space left on device" + what);
    }
    void write_xdmf() {
        // Not fsync'ed: rewritten after every snapshot, and run.h5 itself is not fsync'ed either.
        if (options.write_xdmf) write_file_atomically(xdmf_path, xdmf.render("run.h5"), false);
    }
};

}  // namespace screwdem::io
