#pragma once
/// \file
/// Per material pair contact coefficients, derived once from the materials and interactions (the
/// case's [[materials]] and [[interactions]]) and looked up by (material_i, material_j) in the hot loop. Walls are just
/// another material index. Also the derived time scales `screwdem check` prints: the Rayleigh time
/// (Thornton & Randall 1988 / Li et al. 2005), the Hertz contact time (Johnson 1985, eq. 11.24) and
/// the linear spring-dashpot contact time.

#include <cstdint>
#include <string>
#include <vector>

#include "screwdem/contact/materials.hpp"

namespace screwdem::contact {

/// Coefficients of one material pair (SI units). Plain data, 8-byte aligned, read per contact.
struct PairCoefficients {
    double youngs_eff = 0.0;        ///< Y*: 1/Y* = (1-ν_i²)/E_i + (1-ν_j²)/E_j [Pa] (Johnson 1985, eq. 4.22)
    double shear_eff = 0.0;         ///< G*: 1/G* = 2(2-ν_i)(1+ν_i)/E_i + 2(2-ν_j)(1+ν_j)/E_j [Pa] (LIGGGHTS 3.8)
    double restitution = 1.0;       ///< e in (0, 1] [-]
    double beta = 0.0;              ///< β = ln e / sqrt(ln²e + π²) <= 0 [-] (LIGGGHTS normal_model_hertz.h)
    double friction = 0.0;          ///< Coulomb μ [-]
    double rolling_friction = 0.0;  ///< μ_r [-]
    double rolling_damping = 0.0;   ///< EPSD damping ratio η_r [-]
    double cohesion_energy_density = 0.0;     ///< SJKR k_c [J/m^3]
    double surface_energy = 0.0;              ///< JKR γ [J/m^2]
    double normal_stiffness = 0.0;            ///< linear law k_n [N/m]
    double tangential_stiffness_ratio = 0.0;  ///< linear law k_t / k_n [-]
    bool defined = false;                     ///< false for pairs of materials that never meet (not looked up)

    // Derived per-pair constants, filled by derive(): they take square roots of material constants
    // out of the per-contact work (one sqrt per contact serves both damping coefficients).
    double hertz_normal_damping = 0.0;             ///< -2 sqrt(5/6) β sqrt(2 Y*): γ_n = this · sqrt(m* sqrt(R* δ))
    double hertz_tangential_damping = 0.0;         ///< -2 sqrt(5/6) β sqrt(8 G*): γ_t = this · sqrt(m* sqrt(R* δ))
    double linear_tangential_damping_ratio = 0.0;  ///< sqrt(k_t/k_n): γ_t = γ_n · this (linear law)

    /// Fills the derived constants from the primary ones; call after setting them.
    void derive();
};

/// β(e) = ln e / sqrt(ln²e + π²), the damping ratio of a linear oscillator with restitution e.
double damping_ratio_from_restitution(double e);

/// Symmetric n × n table of PairCoefficients over the materials (walls included).
class InteractionTable {
public:
    InteractionTable() = default;
    /// Builds the table from explicit materials and interactions. Every pair that can meet must
    /// have an [[interactions]] block: particle-particle and particle-wall pairs among the names in
    /// `particle_materials` and `wall_materials` (wall-wall pairs never meet); when both lists are
    /// empty, every pair of materials. A missing or duplicated pair or an unknown material name
    /// throws InputError naming the file and line and the fix.
    InteractionTable(const std::vector<Material>& materials, const std::vector<Interaction>& interactions,
                     const std::vector<std::string>& particle_materials = {},
                     const std::vector<std::string>& wall_materials = {}, const std::string& source_file = {});
    /// Coefficients of the pair (a, b); symmetric.
    const PairCoefficients& pair(std::uint32_t a, std::uint32_t b) const { return table_[a * n_ + b]; }
    /// Number of materials.
    std::uint32_t material_count() const { return n_; }
    /// Index of the material with this name; throws InputError if unknown.
    std::uint32_t index_of(const std::string& name, const SourceLocation& where = {}) const;
    /// Material names in index order.
    const std::vector<Material>& materials() const { return materials_; }

    /// Largest μ over defined pairs.
    double max_friction() const;
    /// Largest μ_r over defined pairs.
    double max_rolling_friction() const;
    /// Largest SJKR energy density k_c and JKR surface energy γ over defined pairs.
    double max_cohesion_energy_density() const;
    double max_surface_energy() const;

private:
    std::uint32_t n_ = 0;
    std::vector<PairCoefficients> table_;
    std::vector<Material> materials_;
};

/// Rayleigh time t_R = π R sqrt(ρ/G) / (0.1631 ν + 0.8766) [s] of a sphere of radius R [m] of a
/// material with G = E / (2(1+ν)) (Li, Xu & Thornton 2005, eq. 3).
double rayleigh_time(const Material& m, double radius);

/// Hertz contact duration t_H = 2.868266 (m*² / (R* Y*² v))^(1/5) [s] of an elastic impact at
/// relative normal speed v [m/s] (Johnson 1985, §11.4; 2.868266 = 2 × 1.471638 × (15/16)^(2/5)).
double hertz_contact_time(double effective_mass, double effective_radius, double youngs_eff, double impact_speed);

/// Contact duration of the linear spring-dashpot t_c = π / sqrt(k/m* - (γ/2m*)²) with the damping
/// from restitution e, i.e. t_c = sqrt(m*/k) sqrt(ln²e + π²) [s].
double linear_contact_time(double effective_mass, double normal_stiffness, double restitution);

/// Hertz maximum overlap δ_max = (15 m* v² / (16 Y* sqrt(R*)))^(2/5) [m] (Johnson 1985, eq. 11.23).
double hertz_max_overlap(double effective_mass, double effective_radius, double youngs_eff, double impact_speed);

}  // namespace screwdem::contact
