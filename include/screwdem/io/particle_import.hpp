#pragma once
/// \file
/// Importers for packings made by other codes: LAMMPS/LIGGGHTS data files (atom style granular or
/// sphere, plain or gzip-compressed) and CSV files with a header. Both return plain records; the
/// sim module turns them into ParticleStore entries (with its own materials and ids if it wishes).
/// Every problem is an InputError naming file:line (and column for CSV).

#include <array>
#include <cstdint>
#include <string>
#include <vector>

#include "screwdem/core/vec3.hpp"

namespace screwdem::io {

/// One imported sphere (SI units).
struct ImportedParticle {
    std::uint64_t id = 0;               ///< id from the file (LAMMPS atom id; CSV "id" or 1-based row number)
    Vec3 position;                      ///< centre [m] as written (LAMMPS: wrapped into the box)
    Vec3 velocity;                      ///< [m/s] (zero when the file has none)
    Vec3 angular_velocity;              ///< [rad/s] (zero when the file has none)
    double radius = 0.0;                ///< [m]
    double density = 0.0;               ///< [kg/m^3] (0 when the file has none)
    std::uint32_t type = 0;             ///< LAMMPS atom type (1-based) or CSV "material"/"type" (0 when absent)
    std::array<int, 3> image{0, 0, 0};  ///< LAMMPS periodic image flags ix iy iz (0 when absent)
};

/// The content of an imported file.
struct ImportedParticles {
    std::string source;                       ///< file path
    std::vector<ImportedParticle> particles;  ///< in file order
    bool has_box = false;                     ///< box bounds given (LAMMPS header)
    Vec3 box_lo, box_hi;                      ///< box bounds [m] when has_box
    bool has_velocities = false;              ///< velocities were in the file
    bool has_angular_velocities = false;      ///< angular velocities were in the file
    bool has_density = false;                 ///< densities were in the file
    bool has_ids = false;                     ///< ids were in the file (else 1..N)
    bool has_types = false;                   ///< types/materials were in the file
};

/// Reads a LAMMPS/LIGGGHTS data file (write_data) for atom style granular/sphere: header counts and
/// "xlo xhi" bounds, an "Atoms" section of `id type diameter density x y z [ix iy iz]`, an optional
/// "Velocities" section of `id vx vy vz wx wy wz`; other sections are skipped. Files ending in .gz
/// are decompressed on the fly (zlib). Triclinic boxes are rejected.
ImportedParticles read_lammps_data(const std::string& path);

/// Reads a CSV file whose first non-comment line names the columns: x,y,z and radius or diameter
/// are required; vx,vy,vz, wx,wy,wz, density, material (or type), id are optional. '#' starts a
/// comment line. Columns are separated by commas (surrounding blanks ignored).
ImportedParticles read_particle_csv(const std::string& path);

/// Dispatch on `format` ("lammps-data", "csv" or "auto": .csv → CSV, else LAMMPS data).
ImportedParticles read_particle_file(const std::string& path, const std::string& format = "auto");

}  // namespace screwdem::io
