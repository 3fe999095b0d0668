#pragma once
/// \file
/// On-the-fly coarse-graining of particle and contact data into continuum fields, averaged in time.
///
/// Fields at position r (Goldhirsch 2010, Granular Matter 12:239; Weinhart et al. 2012, Granular
/// Matter 14:289; Weinhart et al. 2016, Powder Technol. 293:138; equation numbers not quoted
/// because they were not re-checked against the papers when this was written),
/// with W the grid kernel (tensor product of 1-D kernels over the resolved axes, cell-averaged):
///   density        ρ(r)    = Σ_i m_i W(r - r_i)
///   volume fraction φ(r)   = Σ_i V_i W(r - r_i)                      (V_i = 4/3 π R_i³)
///   momentum       p(r)    = Σ_i m_i v_i W(r - r_i),  velocity u = p / ρ
///   kinetic stress σᵏ(r)   = Σ_i m_i v'_i ⊗ v'_i W(r - r_i),  v'_i = v_i - u(r)
///   contact stress σᶜ(r)   = -Σ_c f_c ⊗ b_c ∫₀¹ W(r - r_i - s b_c) ds
/// with compressive stress positive. For a pair contact c = (i, j), f_c is the force on i and
/// b_c = r_j - r_i (minimum image) the branch vector; each pair appears once (Weinhart et al. 2012,
/// contact stress summed over i < j). For a wall contact b_c = c_c - r_i runs from the centre of i to the
/// contact point, where the wall's share of the stress ends (Weinhart et al. 2012, the boundary
/// term of the stress; the convention MercuryDPM's coarse-graining follows). Cell values are averages of
/// these fields over the cell, computed in closed form (see kernel.hpp) except the branch integral
/// on multi-dimensional or curvilinear grids, which uses Gauss-Legendre quadrature along the branch.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "screwdem/core/running_sums.hpp"
#include "screwdem/cg/fields.hpp"
#include "screwdem/cg/grid.hpp"
#include "screwdem/cg/kernel.hpp"
#include "screwdem/core/vec3.hpp"
#include "screwdem/domain/box.hpp"
#include "screwdem/particles/particle_store.hpp"

namespace screwdem::cg {

/// One contact of the current step, as the sim hands it to the coarse-grainer.
struct ContactSample {
    std::uint32_t i = 0;  ///< slot of the first particle
    std::int64_t j = -1;  ///< slot of the second particle, -1 for a wall
    Vec3 contact_point;   ///< contact point [m] (used for walls; pairs use the centres)
    Vec3 force_on_i;      ///< total contact force on i from j or the wall [N]
};

/// Optional, more expensive fields.
struct FieldOptions {
    bool fabric = false;  ///< also compute coordination number and fabric tensor
};

/// Accumulates time-averaged coarse-grained fields on a fixed grid.
class CoarseGrainer {
public:
    /// Grid, kernel shape and width w [m]; throws InputError if w <= 0 or the grid is invalid.
    CoarseGrainer(const GridSpec& grid, KernelType kernel, double width, FieldOptions options = {});

    /// Adds one sample of the current particle state and contacts to the running average.
    /// Cost O((N + contacts) · cells within the kernel support); periodic axes of `box` wrap.
    void accumulate(const particles::ParticleStore& particles, std::span<const ContactSample> contacts,
                    const domain::Box& box);
    /// The time-averaged fields over all samples so far (zeros before the first sample).
    Fields fields() const;
    /// Number of samples accumulated.
    std::uint64_t samples() const { return samples_; }
    /// Discards all samples.
    void reset();
    /// The running sums behind the averages (particle fields, contact stress) — what a
    /// checkpoint saves so that a window spanning a restart keeps every sample.
    const std::vector<double>& particle_sums() const { return particle_acc_; }
    const std::vector<double>& contact_sums() const { return contact_acc_; }
    /// Puts sums saved from a grainer of the same grid and fields back; false (nothing changed)
    /// when their sizes do not fit this grainer.
    bool restore_sums(std::uint64_t samples, const std::vector<double>& particle, const std::vector<double>& contact) {
        return core::restore_sums_if_sized(samples_, samples, particle_acc_, particle, contact_acc_, contact);
    }
    /// The grid (e.g. to set the helix phase of a rotating screw before a sample).
    Grid& grid() { return grid_; }
    /// The grid.
    const Grid& grid() const { return grid_; }
    /// The 1-D kernel used along every length axis.
    const Kernel1D& kernel() const { return kernel_; }

private:
    struct Weight {
        std::uint32_t cell;
        double w;
    };
    using WeightList = std::vector<Weight>;

    void update_periods(const domain::Box& box);
    void axis_weights(int a, double q, double r, WeightList& out) const;
    /// The weights of the point `lp` along each axis into scratch_; false when an axis has none
    /// (the point touches no cell).
    bool point_weights(const LocalPoint& lp);
    void line_weights(int a, double q, double beta, double s0, double s1, WeightList& out) const;
    bool exact_line(const Vec3& x, const Vec3& b, double& s0, double& s1) const;
    void deposit(const std::array<WeightList, 3>& w, const double* values, std::size_t n, std::vector<double>& acc,
                 std::size_t stride) const;
    void add_particles(const particles::ParticleStore& particles);
    void add_contact(const Vec3& x, const Vec3& b, const Vec3& f);
    void count_contacts(const particles::ParticleStore& particles, std::span<const ContactSample> contacts,
                        const domain::Box& box);

    Grid grid_;
    Kernel1D kernel_;
    FieldOptions options_;
    std::size_t stride_;                // accumulated values per cell for particle fields
    std::vector<double> particle_acc_;  // Σ_samples Σ_i value_i · (cell weight)
    std::vector<double> contact_acc_;   // Σ_samples Σ_c (-f ⊗ b, local frame) · (cell weight)
    std::uint64_t samples_ = 0;
    std::array<double, 3> period_{};  // period of each grid coordinate, 0 if not periodic
    int resolved_axis_ = -1;          // the single smoothed Cartesian axis, else -1
    std::array<WeightList, 3> scratch_;
    std::vector<double> line_weight_;     // per cell Σ_nodes weight of one contact (Cartesian)
    std::vector<std::uint32_t> touched_;  // cells with a non-zero line_weight_
    std::vector<double> contact_count_;   // per particle, for coordination number and fabric
    std::vector<double> contact_fabric_;  // per particle Σ n⊗n (6 symmetric components)
};

}  // namespace screwdem::cg
