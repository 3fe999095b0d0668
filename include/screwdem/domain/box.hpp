#pragma once
/// \file
/// The simulation box: an axis-aligned region, each axis periodic, bounded by plane walls, or open.

#include <array>
#include <cmath>

#include "screwdem/core/vec3.hpp"

namespace screwdem::domain {

/// What happens at the two faces of the box along one axis.
enum class Boundary { periodic, walls, open };

/// Axis-aligned box [m] with per-axis boundary kind.
struct Box {
    Vec3 lo{0, 0, 0};  ///< lower corner [m]
    Vec3 hi{1, 1, 1};  ///< upper corner [m]
    std::array<Boundary, 3> boundary{Boundary::walls, Boundary::walls, Boundary::walls};

    /// Edge length along axis a [m].
    double length(int a) const { return hi[a] - lo[a]; }
    /// True if axis a is periodic.
    bool periodic(int a) const { return boundary[a] == Boundary::periodic; }
    /// True if any axis is periodic.
    bool any_periodic() const { return periodic(0) || periodic(1) || periodic(2); }

    /// Minimum-image separation vector d = a - b (periodic axes wrapped into [-L/2, L/2]).
    /// Positions are wrapped into the box at every neighbour rebuild and drift by less than the
    /// skin between rebuilds, so |d| < 3L/2 and one conditional shift suffices; farther points
    /// (never produced by the engine) fall back to rounding. This avoids a division and a libm
    /// call per pair in the hot loop.
    Vec3 minimum_image(const Vec3& a, const Vec3& b) const {
        Vec3 d = a - b;
        for (int k = 0; k < 3; ++k)
            if (periodic(k)) {
                const double L = length(k), h = 0.5 * L;
                if (d[k] > h) d[k] = d[k] > 3 * h ? d[k] - L * std::nearbyint(d[k] / L) : d[k] - L;
                else if (d[k] < -h) d[k] = d[k] < -3 * h ? d[k] - L * std::nearbyint(d[k] / L) : d[k] + L;
            }
        return d;
    }

    /// Maps a position back into the box along periodic axes.
    Vec3 wrap(Vec3 x) const {
        for (int k = 0; k < 3; ++k)
            if (periodic(k)) {
                const double L = length(k);
                x[k] -= L * std::floor((x[k] - lo[k]) / L);
                if (x[k] >= hi[k]) x[k] -= L;  // guard floating-point edge case x == hi
            }
        return x;
    }

    /// True if x lies inside the box (periodic axes always count as inside).
    bool contains(const Vec3& x) const {
        for (int k = 0; k < 3; ++k)
            if (!periodic(k) && (x[k] < lo[k] || x[k] > hi[k])) return false;
        return true;
    }
};

}  // namespace screwdem::domain
