#pragma once
/// \file
/// The validated, immutable description of a case: plain structs produced by scene::load_case()
/// from a TOML file (see docs/case-format.md for every key, unit and default). Nothing downstream
/// sees TOML. Every value is in SI units. Structs remember where they were defined so later checks
/// (e.g. the time step stability limit, particles that cannot fit) can name the file and line.

#include <array>
#include <cstdint>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/domain/box.hpp"

namespace screwdem::scene {

/// Bulk properties of a solid material. Key: [[materials]].
struct MaterialSpec {
    std::string name;
    double youngs_modulus = 0.0;  ///< E [Pa] (required)
    double poisson_ratio = 0.3;   ///< ν [-]
    double density = 0.0;         ///< ρ [kg/m^3] (required)
    SourceLocation where;
};

/// Normal-force law. Key: contact.normal = "hertz" | "linear".
enum class NormalModel { hertz, linear };
/// Tangential spring variant. Key: contact.tangential_spring = "incremental" | "rescaled".
enum class TangentialSpring { incremental, rescaled };
/// Lever arm from centre to contact point. Key: contact.lever_arm = "radius" | "radius_minus_half_overlap".
enum class LeverArm { radius, radius_minus_half_overlap };
/// Rolling resistance. Key: contact.rolling = "none" | "constant_torque" | "epsd".
enum class RollingModel { none, constant_torque, elastic_plastic_spring_dashpot };
/// Cohesion. Key: contact.cohesion = "none" | "sjkr" | "jkr".
enum class CohesionModel { none, simplified_jkr, jkr };

/// Contact law shared by particle pairs and particle-wall contacts. Key: [contact].
struct ContactSpec {
    NormalModel normal = NormalModel::hertz;
    TangentialSpring tangential_spring = TangentialSpring::incremental;
    LeverArm lever_arm = LeverArm::radius_minus_half_overlap;
    bool clamp_normal_force = false;  ///< clamp F_n >= 0 (attractive damping force removed)
    bool tangential_damping = true;   ///< add -γ_t v_t while sticking (LIGGGHTS default)
    RollingModel rolling = RollingModel::none;
    CohesionModel cohesion = CohesionModel::none;
    SourceLocation where;
};

/// Coefficients of one material pair. Key: [[interactions]] with a = "...", b = "...".
struct InteractionSpec {
    std::string a, b;                               ///< material names (order irrelevant)
    double restitution = 0.5;                       ///< normal coefficient of restitution e in (0, 1]
    double friction = 0.5;                          ///< Coulomb sliding friction μ >= 0
    double rolling_friction = 0.0;                  ///< rolling friction μ_r >= 0 [-]
    double rolling_damping = 0.3;                   ///< EPSD viscous damping ratio η_r [-]
    double cohesion_energy_density = 0.0;           ///< SJKR cohesion energy density k_c [J/m^3]
    double surface_energy = 0.0;                    ///< JKR surface energy γ [J/m^2]
    double normal_stiffness = 0.0;                  ///< linear law: k_n [N/m] (required for linear)
    double tangential_stiffness_ratio = 2.0 / 7.0;  ///< linear law: k_t / k_n [-]
    SourceLocation where;
};

/// Size distribution of inserted particles (radius in metres).
struct SizeDistribution {
    enum class Kind { monodisperse, bidisperse, uniform, normal, lognormal } kind = Kind::monodisperse;
    double radius = 0.0;       ///< monodisperse radius; bidisperse first radius [m]
    double radius2 = 0.0;      ///< bidisperse second radius [m]
    double fraction2 = 0.0;    ///< bidisperse number fraction of radius2 [-]
    double min_radius = 0.0;   ///< uniform / truncation lower bound [m] (normal, lognormal: always set)
    double max_radius = 0.0;   ///< uniform / truncation upper bound [m]
    double mean_radius = 0.0;  ///< normal: mean radius; lognormal: median radius [m]
    double sigma = 0.0;        ///< normal: std dev [m]; lognormal: std dev of ln r [-]
    SourceLocation where;
};

/// A region of space: an axis-aligned box or a cylinder.
struct Region {
    enum class Kind { box, cylinder } kind = Kind::box;
    Vec3 lo, hi;                         ///< box corners [m]
    Vec3 axis_point, axis_dir{1, 0, 0};  ///< cylinder axis point and unit direction
    double radius = 0.0;                 ///< cylinder radius [m]
    double inner_radius = 0.0;           ///< cylinder inner radius (annulus) [m]
    double length = 0.0;                 ///< cylinder length along axis from axis_point [m]
    SourceLocation where;
    /// True if the point lies inside the region.
    bool contains(const Vec3& x) const { return contains_along(x, kind == Kind::box ? Vec3{} : normalized(axis_dir)); }
    /// contains() with the cylinder's unit axis `d` = normalized(axis_dir) computed by the caller
    /// (once for many points).
    bool contains_along(const Vec3& x, const Vec3& d) const {
        if (kind == Kind::box)
            return x.x >= lo.x && x.x <= hi.x && x.y >= lo.y && x.y <= hi.y && x.z >= lo.z && x.z <= hi.z;
        // Cylinder (or annulus) of length `length` starting at axis_point along d: s = (x - p)·d is
        // the axial coordinate, |x - p - s d| the distance from the axis.
        const Vec3 r = x - axis_point;
        const double s = dot(r, d);
        if (s < 0.0 || s > length) return false;
        const double rho2 = norm2(r - s * d);
        return rho2 <= radius * radius && rho2 >= inner_radius * inner_radius;
    }
    /// Volume of the region [m^3].
    double volume() const;
};

/// Particles inserted into a region. Key: [[insertion]].
struct InsertionSpec {
    enum class Kind { fill, rate } kind = Kind::fill;
    /// random: random sequential addition; lattice: jittered cubic lattice; dense: radius growth
    /// with relaxed soft overlaps (sim/dense_fill.hpp), up to random close packing.
    enum class Method { random, lattice, dense } method = Method::random;
    std::string material;
    SizeDistribution size;
    Region region;
    std::uint64_t count = 0;           ///< fill: target particle count (or 0)
    double volume_fraction = 0.0;      ///< fill: target solid fraction of the region (or 0)
    double overlap_tolerance = 0.005;  ///< dense fill: largest overlap / radius left after relaxation [-]
    double mass_rate = 0.0;            ///< rate: inserted mass per second [kg/s]
    double start_time = 0.0;           ///< rate: first insertion [s]
    double end_time = 1e300;           ///< rate: last insertion [s]
    /// rate, level-controlled supply: insert (at mass_rate) only while the mass of the particles
    /// whose centres lie in level_region is below this target [kg]; 0 = no level control.
    double level_mass = 0.0;
    Region level_region;  ///< rate: where the level is measured (default: `region`)
    Vec3 velocity;        ///< initial velocity [m/s]
    std::uint64_t seed = 1;
    SourceLocation where;
};

/// Particles read from a file (LAMMPS/LIGGGHTS data file or CSV). Key: [[import]].
struct ImportSpec {
    std::string file;             ///< absolute path (given relative to the case file)
    std::string format = "auto";  ///< "lammps-data" | "csv" | "auto" (by extension)
    std::string material;         ///< material for all imported particles
    double density = 0.0;         ///< override density [kg/m^3] (0: from file or material)
    SourceLocation where;
};

/// Removal region that records what leaves. Key: [[outlet]].
struct OutletSpec {
    std::string name = "outlet";
    Region region;
    SourceLocation where;
};

/// Time integration. Key: [time].
struct TimeSpec {
    double dt = 0.0;                 ///< time step [s]; 0 = rayleigh_fraction × Rayleigh time
    double rayleigh_fraction = 0.1;  ///< dt / t_Rayleigh when dt is not given [-]
    double end_time = 0.0;           ///< simulated end time [s] (required)
    double max_impact_speed = 1.0;   ///< speed for the reported Hertz contact time [m/s]
    SourceLocation where;
};

/// Neighbour search. Key: [neighbour].
struct NeighbourSpec {
    double skin = 0.0;                ///< Verlet skin [m]; 0 = 0.1 × mean diameter
    std::uint32_t sort_every = 1000;  ///< check locality every N steps, cell-order the particles if it decayed (0: never)
    SourceLocation where;
};

/// What is written and when. Key: [output].
struct OutputSpec {
    double snapshot_interval = 0.0;    ///< particle snapshots every this many seconds (0: first+last)
    double timeseries_interval = 0.0;  ///< energies etc. every this many seconds (0: 100 per run)
    double checkpoint_interval = 0.0;  ///< checkpoints every this many seconds (0: only at the end)
    double log_interval = 0.0;         ///< plain log line every this many wall seconds (0: 5 s)
    double startup_time = 0.0;         ///< feed-rate statistics ignore discharge before this time [s]
    int flow_axis = 0;                 ///< axis (0 x, 1 y, 2 z) normal to the flow_planes
    std::vector<double> flow_planes;   ///< positions [m] of planes whose net mass flux is recorded
    /// Snapshots also at every step k·N, k = 0, 1, ... (0: off; excludes snapshot_interval).
    std::uint64_t snapshot_every_steps = 0;
    /// Snapshots also at these times [s]: strictly increasing, within [0, time.end_time]; each is
    /// written at the step nearest to it.
    std::vector<double> snapshot_times;
    bool snapshot_force = false;     ///< snapshots hold each particle's force of its step [N]
    bool snapshot_torque = false;    ///< snapshots hold each particle's torque of its step [N m]
    bool snapshot_contacts = false;  ///< snapshots hold the contact list of their step
    SourceLocation where;
    /// Where each interval given in the case was written (key, e.g. "output.snapshot_interval"),
    /// so that an interval found below the time step once dt is known can be reported there.
    std::vector<std::pair<std::string, SourceLocation>> interval_where;
};

/// Rejects an output interval that is positive but below the time step `dt` [s] (it would ask for
/// more than one output per step): InputError at the key's file:line with the fix. `dt_key` names
/// where dt comes from ("time.dt" or "time.rayleigh_fraction").
void check_output_intervals(const OutputSpec& output, double dt, const std::string& dt_key);

/// A triangle-mesh wall, from a file in geometries/ or a generator block. Key: [[mesh]].
struct MeshWallSpec {
    std::string name;
    std::string file;       ///< STL/OFF/OBJ absolute path (given relative to the case file), or empty
    std::string generator;  ///< "screw" | "barrel" | "hopper" when no file is given
    std::vector<std::pair<std::string, std::string>> generator_parameters;  ///< key = value (SI)
    std::string material;
    enum class Motion { fixed, rotate, translate } motion = Motion::fixed;
    Vec3 axis_point;                ///< rotation axis point [m]
    Vec3 axis_direction{1, 0, 0};   ///< rotation axis (unit); right-hand rule for ω
    double angular_velocity = 0.0;  ///< ω [rad/s]
    Vec3 velocity;                  ///< translation velocity [m/s]
    double start_time = 0.0;        ///< motion starts at this time [s]
    double spin_up_time = 0.0;      ///< rotate: ω ramps linearly from 0 at start_time over this time [s]
    /// Binned wall stress output (stress_axial_bins > 0): bins along and around an axis.
    std::uint32_t stress_axial_bins = 0;
    std::uint32_t stress_angular_bins = 1;
    double stress_axial_min = 0.0;  ///< [m] along the axis from stress_axis_point
    double stress_axial_max = 0.0;  ///< [m]
    Vec3 stress_axis_point;         ///< [m]
    Vec3 stress_axis_direction{1, 0, 0};
    SourceLocation where;
};

/// On-the-fly coarse-graining into fields φ, ρ, u, σ on a grid. Key: [[cg]].
struct CoarseGrainingSpec {
    std::string name;  ///< group name in run.h5: /fields/<name>
    enum class Grid { cartesian, cylindrical, helical } grid = Grid::cartesian;
    enum class Kernel { gaussian, lucy } kernel = Kernel::gaussian;
    double width = 0.0;  ///< kernel width w [m] (Gaussian σ; Lucy cut-off)
    /// Per axis [lo, hi, cells]: (x, y, z) | (r [m], θ [rad], z [m]) | (r [m], ζ [m], φ [rad]);
    /// cells = 0 averages the axis over [lo, hi].
    std::array<Vec3, 3> axes{};
    Vec3 origin;                ///< point on the symmetry axis [m] (cylindrical, helical)
    Vec3 axis{1, 0, 0};         ///< symmetry axis direction
    Vec3 reference{0, 1, 0};    ///< direction of θ = 0
    double pitch = 0.0;         ///< helix pitch [m] (helical)
    std::string follow_mesh;    ///< helical: the helix phase follows this rotating mesh
    double start = 0.0;         ///< first sample [s]
    double end = 1e300;         ///< last sample [s]
    std::uint64_t every = 100;  ///< sample every N steps
    bool fabric = false;        ///< also coordination number and fabric tensor
    SourceLocation where;
};

/// The whole validated case.
struct Scene {
    std::string source_file;  ///< path of the case file
    std::string title;
    domain::Box box;
    std::string wall_material;  ///< material of the box's plane walls
    SourceLocation box_where;   ///< where [domain] was defined
    Vec3 gravity{0, 0, -9.81};  ///< [m/s^2]
    std::vector<MaterialSpec> materials;
    std::vector<InteractionSpec> interactions;
    ContactSpec contact;
    std::vector<InsertionSpec> insertions;
    std::vector<ImportSpec> imports;
    std::vector<OutletSpec> outlets;
    std::vector<MeshWallSpec> meshes;
    std::vector<CoarseGrainingSpec> coarse_graining;
    TimeSpec time;
    NeighbourSpec neighbour;
    OutputSpec output;
    std::string resolved_toml;  ///< the case with overrides applied (written as case.toml)
};

}  // namespace screwdem::scene
