#pragma once
/// \file
/// Per-mesh output: the total force and torque time series (the drive torque of the screw), and
/// the wall normal and shear stress binned along an axis and around it, in the mesh BODY frame
/// (so a screw's bins turn with it; for a fixed barrel body = world). Stress of bin b averaged
/// over S sampling steps: σ_n = Σ F·n / (S A_b), τ = Σ |F - (F·n) n| / (S A_b), with F the force
/// on the particle (= minus the force on the wall; F·n > 0 presses the wall) and A_b the mesh
/// surface area inside the bin, from the triangles subdivided until the pieces are a quarter of the
/// smallest bin size (each piece counted in the bin of its centroid).

#include <cstdint>
#include <vector>

#include "screwdem/core/running_sums.hpp"
#include "screwdem/core/vec3.hpp"

namespace screwdem::walls {

class MeshWall;
struct WallLoads;

/// Geometry of the stress bins (body frame).
struct StressBinning {
    Vec3 axis_point;                    ///< origin of the axial coordinate s [m]
    Vec3 axis_direction{0, 0, 1};       ///< axis (normalised on use)
    Vec3 reference_direction{1, 0, 0};  ///< θ = 0 direction (made orthogonal to the axis)
    double axial_min = 0.0;             ///< first bin starts at s = axial_min [m]
    double axial_max = 1.0;             ///< last bin ends at s = axial_max [m]
    int axial_bins = 1;                 ///< bins along the axis
    int angular_bins = 1;               ///< bins around the axis over [0, 2π)
};

/// Accumulator of binned wall stress of one mesh.
class WallStressBins {
public:
    /// Computes the bin areas from the mesh triangles.
    WallStressBins(const MeshWall& mesh, const StressBinning& binning);

    /// Bin of a body-frame point (axial index × angular_bins + angular index), -1 outside.
    int bin_of(const Vec3& x_body) const;
    /// Adds one contact: body-frame point, unit normal (wall to particle), force on the particle.
    void add(const Vec3& point, const Vec3& normal, const Vec3& force_on_particle);
    /// Closes one sampling step.
    void finish_sample() { ++samples_; }
    /// Clears sums and sample count (not the areas).
    void reset();

    /// Number of bins.
    std::size_t size() const { return area_.size(); }
    /// Mesh area in bin b [m^2].
    double area(std::size_t b) const { return area_[b]; }
    /// Time-averaged normal stress in bin b [Pa] (0 for empty bins or no samples).
    double normal_stress(std::size_t b) const { return average(normal_sum_[b], b); }
    /// Time-averaged shear stress in bin b [Pa].
    double shear_stress(std::size_t b) const { return average(shear_sum_[b], b); }
    /// Sampling steps accumulated.
    std::uint64_t samples() const { return samples_; }
    /// The binning.
    const StressBinning& binning() const { return binning_; }
    /// Accumulated normal force per bin over the samples [N] (for checkpoints).
    const std::vector<double>& normal_sums() const { return normal_sum_; }
    /// Accumulated shear force magnitude per bin over the samples [N] (for checkpoints).
    const std::vector<double>& shear_sums() const { return shear_sum_; }
    /// Continues the averages of a checkpointed run; false (nothing changed) when the number of
    /// bins differs from this binning's.
    bool restore_sums(std::uint64_t samples, const std::vector<double>& normal, const std::vector<double>& shear) {
        return core::restore_sums_if_sized(samples_, samples, normal_sum_, normal, shear_sum_, shear);
    }

private:
    double average(double sum, std::size_t b) const {
        return samples_ == 0 || area_[b] <= 0.0 ? 0.0 : sum / (static_cast<double>(samples_) * area_[b]);
    }
    StressBinning binning_;
    Vec3 axis_, e1_, e2_;
    std::vector<double> area_, normal_sum_, shear_sum_;
    std::uint64_t samples_ = 0;
};

/// Time series of a mesh's total load.
struct WallLoadSeries {
    std::vector<double> time;  ///< sample times [s]
    std::vector<Vec3> force;   ///< total force on the mesh [N]
    std::vector<Vec3> torque;  ///< total torque about the axis point [N m]

    /// Appends the current loads.
    void record(double t, const WallLoads& loads);
};

}  // namespace screwdem::walls
