#pragma once
/// \file
/// run.h5 (HDF5) and its XDMF companion run.xmf: particle snapshots, time series, tables, named
/// datasets and wall-mesh frames, appended as the run goes. After every append the file is flushed
/// (H5Fflush) with the metadata cache configured so that nothing reaches the disk between flushes:
/// a run killed at any moment (SIGKILL included) leaves a readable file holding everything up to the
/// last completed append. The layout, units and guarantees are documented in docs/output.md.

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "screwdem/core/triangle_mesh.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/io/contact_output.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::io {

/// A named column with its unit string (e.g. {"wall_force_x", "N"}).
struct SeriesColumn {
    std::string name;   ///< dataset name under /timeseries (or column name of a table)
    std::string units;  ///< SI unit, "1" for dimensionless counts and ratios
};

/// The standard time-series row (one per sample).
struct TimeSample {
    double time = 0.0;                    ///< simulated time [s]
    std::uint64_t step = 0;               ///< step number [-]
    double kinetic_energy = 0.0;          ///< translational kinetic energy Σ ½ m v² [J]
    double rotational_energy = 0.0;       ///< rotational kinetic energy Σ ½ I ω² [J]
    double elastic_energy = 0.0;          ///< elastic energy stored in contacts [J]
    std::uint64_t contact_count = 0;      ///< particle-particle plus particle-wall contacts [-]
    double max_overlap_ratio = 0.0;       ///< max over contacts of overlap / radius [-]
    std::uint64_t particles_present = 0;  ///< particles in the domain [-]
};

/// Value of an HDF5 attribute written by RunFile.
using AttributeValue = std::variant<double, std::int64_t, std::string, std::vector<double>>;

/// A named attribute.
struct Attribute {
    std::string name;      ///< attribute name
    AttributeValue value;  ///< its value
};

/// Options fixed when the file is created.
struct RunFileOptions {
    std::vector<SeriesColumn> extra_series;  ///< extra /timeseries/<name> columns (float64)
    std::size_t chunk_rows = 1024;           ///< rows per chunk of time series and tables
    bool write_xdmf = true;                  ///< maintain run.xmf next to run.h5
    /// Continue an existing run.h5 (restart) instead of creating a new one: everything after
    /// `resume_step` / `resume_time` (and anything uncommitted) is cut off, see RunFile().
    bool resume = false;
    std::uint64_t resume_step = 0;  ///< last step to keep (time series rows, snapshots)
    double resume_time = 0.0;       ///< last time to keep [s] (mesh frames, table rows with a "time" first column)
    /// Keep the kill-safety settings (no metadata eviction between flushes, no free-space reuse).
    /// false exists only so tests can measure what these settings buy.
    bool kill_safe = true;
};

/// Writer of <folder>/run.h5 and <folder>/run.xmf. Move-only; closes the file on destruction.
class RunFile {
public:
    /// Creates (truncating) <folder>/run.h5; the folder must exist. With options.resume, opens the
    /// existing file instead and cuts it back to the checkpoint: time-series rows with step >
    /// resume_step, snapshots with step > resume_step and mesh frames with time > resume_time are
    /// removed (as is anything beyond the commit counters), run.xmf is rebuilt; a table is cut
    /// back (committed rows with first column "time" <= resume_time) when it is next appended to.
    /// The extra series must be the same as when the file was created. Throws std::runtime_error.
    RunFile(const std::string& folder, RunFileOptions options = {});
    ~RunFile();
    RunFile(RunFile&&) noexcept;
    RunFile& operator=(RunFile&&) noexcept;
    RunFile(const RunFile&) = delete;
    RunFile& operator=(const RunFile&) = delete;

    /// Appends /snapshots/NNNNNN (time [s], step) with id, position, velocity, angular_velocity,
    /// radius and material of every particle; rewrites run.xmf; flushes.
    void append_snapshot(double time, std::uint64_t step, const particles::ParticleStore& particles);
    /// As above, with the optional force and torque arrays and contact list of `extras` in the
    /// snapshot group (and in run.xmf: point attributes of the particles, a grid "contacts").
    void append_snapshot(double time, std::uint64_t step, const particles::ParticleStore& particles,
                         const SnapshotExtras& extras);

    /// Appends one row to every /timeseries dataset; `extras` holds the registered extra columns in
    /// registration order (its size must match). Flushes.
    void append_sample(const TimeSample& sample, std::span<const double> extras = {});

    /// Index of a registered extra column in the `extras` span (throws std::out_of_range).
    std::size_t extra_column(std::string_view name) const;

    /// Appends rows to the float64 table at `path` (e.g. "/outlet/removed"), row-major
    /// (rows.size() = n_rows × columns.size()). Created on first use as an extendible dataset
    /// (1-D for one column, else n × columns) with string attributes "columns" and "units"
    /// (comma-separated); later calls must pass the same columns. Flushes.
    void append_table_rows(const std::string& path, const std::vector<SeriesColumn>& columns,
                           std::span<const double> rows);

    /// Writes (replacing any previous one) a float64 dataset of shape `dims` at `path` with the
    /// given attributes, e.g. coarse-grained fields. Flushes.
    void write_dataset(const std::string& path, const std::vector<std::size_t>& dims, std::span<const double> data,
                       const std::vector<Attribute>& attributes = {});

    /// Writes an attribute on the root group (e.g. case hash, screwdem version). Flushes.
    void set_root_attribute(const Attribute& attribute);

    /// Appends frame /meshes/<name>/NNNNNN (attribute time [s]) with vertices (V×3 [m]) and
    /// triangles (T×3 uint32), adds it to run.xmf, flushes. Add a static wall once at t = 0.
    void add_mesh_frame(const std::string& name, double time, const std::vector<Vec3>& vertices,
                        const std::vector<std::array<std::uint32_t, 3>>& triangles);
    /// add_mesh_frame(mesh.name, time, mesh.vertices, mesh.triangles).
    void add_mesh_frame(const TriangleMesh& mesh, double time);

    /// Number of snapshots written.
    std::size_t snapshot_count() const;
    /// Number of time-series rows written.
    std::size_t sample_count() const;
    /// Path of run.h5.
    const std::string& h5_path() const;
    /// Path of run.xmf.
    const std::string& xdmf_path() const;

    /// Flushes and closes the file (also done by the destructor); further calls throw.
    void close();

    /// After a failed write (disk full): gives up the file without writing anything more, so it
    /// keeps the state of its last completed append (the same state a kill leaves, readable).
    /// The HDF5 identifiers are left open on purpose (closing would flush into the full disk):
    /// the process must then end with std::_Exit, skipping the library's exit handler; see
    /// abandoned_any(). Further calls throw (abandon() itself may be called again).
    void abandon();
    /// True when some RunFile of this process was abandoned.
    static bool abandoned_any();

private:
    struct Impl;
    std::unique_ptr<Impl> impl_;
};

}  // namespace screwdem::io
