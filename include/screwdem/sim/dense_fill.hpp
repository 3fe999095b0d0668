#pragma once
/// \file
/// Dense fill by radius growth, for solid fractions that random sequential addition cannot reach
/// (it jams at 0.38, lower among the flights of a screw). The protocol is the isotropic
/// compression of soft frictionless spheres of O'Hern, Silbert, Liu & Nagel (2003, Phys. Rev. E
/// 68:011306, §II), in the spirit of Lubachevsky & Stillinger (1990, J. Stat. Phys. 60:561):
///  1. radii a_i are drawn from the size distribution until Σ (4/3) π a_i³ reaches φ V_free, where
///     V_free is the region minus the parts inside solid meshes (the screw), estimated on a
///     stratified sample of points;
///  2. the particles are placed without overlap at radii s0 a_i (random sequential addition at a
///     loose solid fraction of 0.2);
///  3. the scale s grows towards 1 in steps; after each step the harmonic overlap energy
///     U = ½ Σ δ² of the particle pairs, the region's faces and the mesh triangles is minimised by
///     FIRE (Bitzek et al. 2006, Phys. Rev. Lett. 97:170201; the variant of Guénolé et al. 2020,
///     Comput. Mater. Sci. 175:109584, §2) until the largest overlap is below the tolerance.
/// The stage is pure geometry (no time, no friction, no gravity) and runs once, when the case is
/// set up: a restart takes the particles from its checkpoint and never repeats it. Along a periodic
/// axis that the region spans from face to face (a periodic screw channel) the region has no faces;
/// elsewhere its faces confine the particles. Everything is serial and seeded, so a fill is
/// reproducible bit for bit.

#include <cstdint>
#include <random>
#include <vector>

#include "screwdem/domain/box.hpp"
#include "screwdem/particles/particle_store.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/insertion.hpp"
#include "screwdem/walls/closest_point.hpp"

namespace screwdem::sim {

/// What a dense fill reached.
struct DenseFillReport {
    std::uint64_t inserted = 0;      ///< particles placed
    double inserted_volume = 0.0;    ///< Σ (4/3) π a_i³ [m^3]
    double region_volume = 0.0;      ///< volume of the region [m^3]
    double free_volume = 0.0;        ///< region volume outside solid meshes [m^3]
    double free_volume_error = 0.0;  ///< standard error of the stratified estimate of free_volume [m^3]
    double volume_fraction = 0.0;    ///< inserted_volume / free_volume [-]
    double max_overlap_ratio = 0.0;  ///< largest overlap / radius left (pairs: the smaller radius) [-]
    std::uint64_t growth_steps = 0;  ///< growth steps of the radius scale
    std::uint64_t iterations = 0;    ///< FIRE iterations over all steps
};

/// Fills spec.region (method = "dense") to spec.volume_fraction of its free volume. `triangles`
/// are the mesh walls in the world frame at t = 0 (the particles must not overlap them), `clear`
/// the insertion predicate (clear(x, 0) is false inside a solid mesh); particles already in
/// `store` stay where they are and are obstacles; `gravity` [m/s^2] holds a packing whose region
/// is open upwards. Throws InputError naming the [[insertion]] region when the region is not
/// closed (a face beyond which no mesh, domain wall or periodic image stands, checked by rays
/// through each face before anything is placed), when the target cannot be reached (the region
/// jams below it; the message gives the fraction reached) or when the region has no free volume.
DenseFillReport dense_fill(particles::ParticleStore& store, const scene::InsertionSpec& spec,
                           std::uint32_t material_index, double density, const domain::Box& box,
                           const std::vector<walls::TriangleGeometry>& triangles, const ClearancePredicate& clear,
                           const Vec3& gravity, std::uint64_t& next_id, std::mt19937_64& rng);

}  // namespace screwdem::sim
