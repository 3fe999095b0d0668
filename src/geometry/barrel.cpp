/// \file
/// Barrel wall (cylinder with optional caps, exit slot and inlet opening) and the hopper on top.
/// Both are walls around the particle space: normals point into it (see barrel.hpp).

#include "screwdem/geometry/barrel.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/cgal_bridge.hpp"
#include "screwdem/geometry/sampling.hpp"
#include "screwdem/geometry/validation.hpp"

namespace screwdem::geometry {
namespace {

[[noreturn]] void bad(const std::string& part, const std::string& key, const std::string& what, const std::string& fix) {
    throw InputError(SourceLocation{part}, key, what, fix);
}

/// Sorted breakpoints, each interval split into ceil(length / max_step) equal cells.
std::vector<double> subdivide(std::vector<double> bp, double max_step) {
    std::sort(bp.begin(), bp.end());
    std::vector<double> out;
    for (std::size_t i = 0; i + 1 < bp.size(); ++i) {
        const double a = bp[i], b = bp[i + 1];
        if (b - a < 1e-12 * (1.0 + std::abs(b))) continue;
        const int n = std::max(1, static_cast<int>(std::ceil((b - a) / max_step - 1e-9)));
        for (int k = 0; k < n; ++k) out.push_back(a + (b - a) * k / n);
    }
    out.push_back(bp.back());
    return out;
}

/// cos/sin of multiples of π/2 as exact 0: keeps the top line exactly at y = 0, so corefinement
/// with an inlet prism does not create needle triangles from a 1e-18 m offset.
double snap(double c) { return std::abs(c) < 1e-14 ? 0.0 : c; }

double wrap_angle(double a) {  // into [0, 2π)
    a = std::fmod(a, 2.0 * pi);
    return a < 0 ? a + 2.0 * pi : a;
}

/// Whether the cell centred at (x, φ) lies in the exit slot or a rectangular (wedge) inlet.
bool in_opening(const BarrelParams& b, double x, double phi) {
    if (b.slot != SlotSide::none) {
        const double x_hi = b.x0 + b.length - b.slot_offset, x_lo = x_hi - b.slot_length;
        const double centre = b.slot == SlotSide::top ? 0.5 * pi : 1.5 * pi;
        double d = std::abs(wrap_angle(phi) - centre);
        d = std::min(d, 2.0 * pi - d);
        if (x > x_lo && x < x_hi && d < 0.5 * b.slot_angle) return true;
    }
    const HopperParams& h = b.inlet;
    if (h.shape == HopperShape::wedge && std::abs(x - h.x_center) < 0.5 * h.bottom_length && std::sin(phi) > 0 &&
        std::abs(b.radius * std::cos(phi)) < 0.5 * h.bottom_width)
        return true;
    return false;
}

using Quad = std::array<std::uint32_t, 4>;
void add_quad(TriangleMesh& m, const Quad& q) {
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
}

/// Closed loop of (x, y) points, counter-clockwise seen from +z, outlining the hopper opening.
std::vector<std::array<double, 2>> opening_loop(const HopperParams& h) {
    std::vector<std::array<double, 2>> loop;
    if (h.shape == HopperShape::conical) {
        for (int k = 0; k < h.segments; ++k) {                   // half-segment offset: no vertex on the y = 0 line,
            const double a = 2.0 * pi * (k + 0.5) / h.segments;  // where the barrel has its top vertices
            loop.push_back({h.x_center + h.bottom_radius * std::cos(a), h.bottom_radius * std::sin(a)});
        }
        return loop;
    }
    // Wedge: long sides y = ∓w/2 in `n_long` cells; across the ends the barrel angle φ is sampled
    // uniformly (y = R cos φ) so the neck's bottom edge follows the barrel arc.
    const double R = h.barrel_radius, hw = 0.5 * h.bottom_width, hl = 0.5 * h.bottom_length;
    const int n_across = h.segments;
    const int n_long = std::max(1, static_cast<int>(std::lround(n_across * h.bottom_length / h.bottom_width)));
    const double phi_lo = std::acos(hw / R), phi_hi = pi - phi_lo;
    for (int i = 0; i < n_long; ++i) loop.push_back({h.x_center - hl + 2.0 * hl * i / n_long, -hw});
    for (int i = 0; i < n_across; ++i)
        loop.push_back({h.x_center + hl, R * std::cos(phi_hi - (phi_hi - phi_lo) * i / n_across)});
    for (int i = 0; i < n_long; ++i) loop.push_back({h.x_center + hl - 2.0 * hl * i / n_long, hw});
    for (int i = 0; i < n_across; ++i)
        loop.push_back({h.x_center - hl, R * std::cos(phi_lo + (phi_hi - phi_lo) * i / n_across)});
    return loop;
}

}  // namespace

void check_hopper(const HopperParams& h) {
    const std::string P = "hopper";
    if (h.shape == HopperShape::none) return;
    const double R = h.barrel_radius;
    if (!(R > 0)) bad(P, "barrel_radius", "must be > 0", "radius of the barrel the hopper sits on, in m");
    if (h.shape == HopperShape::conical && !(h.bottom_radius > 0 && h.bottom_radius < R))
        bad(P, "bottom_radius", "must be in (0, barrel_radius)", "the neck must fit on the barrel top");
    if (h.shape == HopperShape::wedge && !(h.bottom_width > 0 && h.bottom_width < 2.0 * R && h.bottom_length > 0))
        bad(P, "bottom_width", "wedge opening needs 0 < bottom_width < 2 barrel_radius and bottom_length > 0",
            "give the opening's axial length and width in m");
    if (!(h.neck_height > 0 && h.height > 0)) bad(P, "height", "height and neck_height must be > 0", "give them in m");
    if (!(h.wall_angle >= 0 && h.wall_angle < 0.5 * pi))
        bad(P, "wall_angle", "must be in [0, π/2) rad", "inclination of the walls from the vertical, in rad");
    if (h.segments < 4 || h.height_segments < 1)
        bad(P, "segments", "resolution too low", "use segments >= 4 and height_segments >= 1");
}

void check_barrel(const BarrelParams& b) {
    const std::string P = "barrel";
    if (!(b.radius > 0)) bad(P, "radius", "must be > 0", "inner barrel radius in m");
    if (!(b.length > 0)) bad(P, "length", "must be > 0", "barrel length in m");
    if (b.segments < 8) bad(P, "segments", "must be >= 8", "segments around the barrel");
    if (!(b.max_axial_cell > 0)) bad(P, "max_axial_cell", "must be > 0", "largest axial cell in m");
    if (b.slot != SlotSide::none) {
        if (!(b.slot_length > 0 && b.slot_offset >= 0 && b.slot_offset + b.slot_length <= b.length))
            bad(P, "slot_length", "slot must lie on the barrel: 0 < slot_length, slot_offset + slot_length <= length",
                "shorten the slot or move it (slot_offset is measured from the outlet end)");
        if (!(b.slot_angle > 0 && b.slot_angle < 2.0 * pi))
            bad(P, "slot_angle", "must be in (0, 2π) rad", "angular width of the slot in rad");
    }
    if (b.inlet.shape != HopperShape::none) {
        check_hopper(b.inlet);
        if (std::abs(b.inlet.barrel_radius - b.radius) > 1e-12 * b.radius)
            bad(P, "inlet_barrel_radius", "the inlet's barrel_radius differs from the barrel radius",
                "use the same radius for barrel and hopper");
        const double half = b.inlet.shape == HopperShape::conical ? b.inlet.bottom_radius : 0.5 * b.inlet.bottom_length;
        if (b.inlet.x_center - half <= b.x0 || b.inlet.x_center + half >= b.x0 + b.length)
            bad(P, "inlet_x", "the inlet opening does not lie strictly inside the barrel length",
                "move the hopper (x_center) or make the opening smaller");
    }
}

GeneratedMesh generate_barrel(const BarrelParams& b) {
    check_barrel(b);
    const double R = b.radius, x1 = b.x0 + b.length;
    std::vector<double> xb{b.x0, x1}, ab{0.0, 2.0 * pi};
    if (b.slot != SlotSide::none) {
        xb.push_back(x1 - b.slot_offset);
        xb.push_back(x1 - b.slot_offset - b.slot_length);
        const double c = b.slot == SlotSide::top ? 0.5 * pi : 1.5 * pi;
        ab.push_back(wrap_angle(c - 0.5 * b.slot_angle));
        ab.push_back(wrap_angle(c + 0.5 * b.slot_angle));
    }
    if (b.inlet.shape == HopperShape::wedge) {
        xb.push_back(b.inlet.x_center - 0.5 * b.inlet.bottom_length);
        xb.push_back(b.inlet.x_center + 0.5 * b.inlet.bottom_length);
        ab.push_back(std::acos(0.5 * b.inlet.bottom_width / R));
        ab.push_back(pi - std::acos(0.5 * b.inlet.bottom_width / R));
    }
    const std::vector<double> xs = subdivide(xb, b.max_axial_cell);
    std::vector<double> as = subdivide(ab, 2.0 * pi / b.segments);
    as.pop_back();  // 2π is angle 0 again
    const int na = static_cast<int>(xs.size()), nphi = static_cast<int>(as.size());

    GeneratedMesh g;
    TriangleMesh& m = g.mesh;
    m.name = "barrel";
    for (double x : xs)
        for (double a : as) m.vertices.emplace_back(x, R * snap(std::cos(a)), R * snap(std::sin(a)));
    auto id = [&](int i, int k) { return static_cast<std::uint32_t>(i * nphi + (k % nphi)); };
    for (int i = 0; i + 1 < na; ++i)
        for (int k = 0; k < nphi; ++k) {
            const double a_hi = k + 1 < nphi ? as[k + 1] : 2.0 * pi;
            if (in_opening(b, 0.5 * (xs[i] + xs[i + 1]), 0.5 * (as[k] + a_hi))) continue;
            add_quad(m, {id(i, k), id(i + 1, k), id(i + 1, k + 1), id(i, k + 1)});  // normal -e_r (inward)
        }
    if (b.closed_start || b.closed_end) {
        const auto c = static_cast<std::uint32_t>(m.vertices.size());
        m.vertices.emplace_back(b.x0, 0.0, 0.0);
        m.vertices.emplace_back(x1, 0.0, 0.0);
        for (int k = 0; k < nphi; ++k) {
            if (b.closed_start) m.triangles.push_back({c, id(0, k), id(0, k + 1)});              // +x
            if (b.closed_end) m.triangles.push_back({c + 1, id(na - 1, k + 1), id(na - 1, k)});  // -x
        }
    }
    if (b.inlet.shape == HopperShape::conical) {
        // z range deliberately asymmetric about z = R: the prism's wall diagonals then do not pass
        // exactly through the barrel's top line (an edge-edge touch that leaves needle triangles).
        detail::cut_vertical_prism(m, opening_loop(b.inlet), 0.05 * R, 2.7 * R);
        m.name = "barrel";
    }

    ValidationOptions opt;
    opt.check_self_intersection = false;
    g.closed = validate_mesh(m, opt).closed();
    g.mesh_volume = signed_volume(m);
    g.exact_volume = -pi * R * R * b.length;  // of the closed can; normals inward make it negative
    double max_da = 0.0;
    for (int k = 0; k < nphi; ++k) max_da = std::max(max_da, (k + 1 < nphi ? as[k + 1] : 2.0 * pi) - as[k]);
    g.chord_sagitta = R * (1.0 - std::cos(0.5 * max_da));
    g.max_deviation = max_sampled_deviation(m, [&](const Vec3& x) { return barrel_signed_distance(b, x); });
    return g;
}

GeneratedMesh generate_hopper(const HopperParams& h) {
    if (h.shape == HopperShape::none) bad("hopper", "shape", "shape is none", "use conical or wedge");
    check_hopper(h);
    const double R = h.barrel_radius, z_join = R + h.neck_height;
    const auto loop = opening_loop(h);
    const int n = static_cast<int>(loop.size());
    GeneratedMesh g;
    TriangleMesh& m = g.mesh;
    m.name = "hopper";
    const double half_w = h.shape == HopperShape::conical ? h.bottom_radius : 0.5 * h.bottom_width;
    for (const auto& q : loop) m.vertices.emplace_back(q[0], q[1], std::sqrt(R * R - q[1] * q[1]));
    for (int ring = 0; ring <= h.height_segments; ++ring) {
        const double dz = h.height * ring / h.height_segments;
        const double scale = 1.0 + dz * std::tan(h.wall_angle) / half_w;  // walls at wall_angle from vertical
        for (const auto& q : loop) {
            const double x = h.shape == HopperShape::conical ? h.x_center + (q[0] - h.x_center) * scale : q[0];
            m.vertices.emplace_back(x, q[1] * scale, z_join + dz);
        }
    }
    auto id = [&](int ring, int k) { return static_cast<std::uint32_t>(ring * n + (k % n)); };
    for (int ring = 0; ring <= h.height_segments; ++ring)
        for (int k = 0; k < n; ++k)  // loop counter-clockwise from +z: this order gives inward normals
            add_quad(m, {id(ring, k), id(ring + 1, k), id(ring + 1, k + 1), id(ring, k + 1)});
    g.closed = false;
    g.mesh_volume = signed_volume(m);
    g.exact_volume = 0.0;
    const double top = half_w + h.height * std::tan(h.wall_angle);
    g.chord_sagitta = h.shape == HopperShape::conical
                          ? top * (1.0 - std::cos(pi / h.segments))
                          : R * (1.0 - std::cos(0.5 * (pi - 2.0 * std::acos(half_w / R)) / h.segments));
    g.max_deviation = g.chord_sagitta;  // no exact-surface SDF for the hopper: analytic sagitta
    return g;
}

double barrel_signed_distance(const BarrelParams& b, const Vec3& v) {
    // The particle space is {ρ < R} ∩ {x > x0 if capped} ∩ {x < x0+L if capped}, convex: inside, the
    // distance is the smallest face distance; outside, the norm of the positive excesses.
    const double inf = std::numeric_limits<double>::infinity();
    const double e_r = std::hypot(v.y, v.z) - b.radius;
    const double e_0 = b.closed_start ? b.x0 - v.x : -inf;
    const double e_1 = b.closed_end ? v.x - (b.x0 + b.length) : -inf;
    const double worst = std::max({e_r, e_0, e_1});
    if (worst <= 0.0) return -worst;
    const double a = std::max(e_r, 0.0), c = std::max(std::max(e_0, e_1), 0.0);
    return -std::hypot(a, c);
}

bool inside_barrel(const BarrelParams& b, const Vec3& x, double radius) {
    return barrel_signed_distance(b, x) >= radius;
}

}  // namespace screwdem::geometry
