/// \file
/// Helical screw generator: closed shaft prism ∪ closed helical flight solids (CGAL corefinement).

#include "screwdem/geometry/screw.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/geometry/cgal_bridge.hpp"
#include "screwdem/geometry/sampling.hpp"
#include "screwdem/geometry/validation.hpp"

namespace screwdem::geometry {
namespace {

[[noreturn]] void bad(const std::string& key, const std::string& what, const std::string& fix) {
    throw InputError(SourceLocation{"screw"}, key, what, fix);
}

double end_pitch(const ScrewParams& p) { return p.pitch_end > 0.0 ? p.pitch_end : p.pitch; }

using Quad = std::array<std::uint32_t, 4>;
void add_quad(TriangleMesh& m, const Quad& q) {  // q counter-clockwise seen from the normal side
    m.triangles.push_back({q[0], q[1], q[2]});
    m.triangles.push_back({q[0], q[2], q[3]});
}

/// Closed shaft prism with fan end caps, outward normals. The vertex angles are offset by 0.37 of a
/// segment so that they do not line up with the flight's radial edges (keeps corefinement generic).
TriangleMesh shaft_mesh(const ScrewParams& p) {
    TriangleMesh m;
    m.name = "shaft";
    const int ns = p.shaft_segments, na = p.shaft_axial_segments;
    for (int i = 0; i <= na; ++i) {
        const double x = p.x0 + p.shaft_length * i / na;
        for (int k = 0; k < ns; ++k) {
            const double a = 2.0 * pi * (k + 0.37) / ns;
            m.vertices.emplace_back(x, p.shaft_radius * std::cos(a), p.shaft_radius * std::sin(a));
        }
    }
    auto id = [&](int i, int k) { return static_cast<std::uint32_t>(i * ns + (k % ns)); };
    for (int i = 0; i < na; ++i)
        for (int k = 0; k < ns; ++k) add_quad(m, {id(i, k), id(i, k + 1), id(i + 1, k + 1), id(i + 1, k)});
    const auto c0 = static_cast<std::uint32_t>(m.vertices.size());
    m.vertices.emplace_back(p.x0, 0.0, 0.0);
    m.vertices.emplace_back(p.x0 + p.shaft_length, 0.0, 0.0);
    for (int k = 0; k < ns; ++k) {
        m.triangles.push_back({c0, id(0, k + 1), id(0, k)});        // normal -x
        m.triangles.push_back({c0 + 1, id(na, k), id(na, k + 1)});  // normal +x
    }
    return m;
}

/// Closed flight solid of start s, outward normals. Its inner rim r_in is buried in the shaft.
void add_flight(TriangleMesh& m, const ScrewParams& p, int s, double r_in) {
    const int nth = std::max(4, static_cast<int>(std::ceil(p.turns * p.segments_per_turn - 1e-9)));
    const int nr = p.radial_segments;
    const double th_max = 2.0 * pi * p.turns, ht = 0.5 * p.flight_thickness;
    std::vector<double> radii{r_in};
    for (int k = 1; k <= nr; ++k) radii.push_back(p.shaft_radius + (p.flight_radius - p.shaft_radius) * k / nr);
    const auto base = static_cast<std::uint32_t>(m.vertices.size());
    const int per_side = (nth + 1) * (nr + 1);
    for (int side = 0; side < 2; ++side)  // 0: back face x_c - t/2, 1: front face x_c + t/2
        for (int j = 0; j <= nth; ++j) {
            const double th = th_max * j / nth;
            const double psi = th + p.phase + 2.0 * pi * s / p.starts;
            const double x = flight_centre_x(p, th) + (side ? ht : -ht);
            for (double r : radii) m.vertices.emplace_back(x, r * std::cos(psi), r * std::sin(psi));
        }
    auto B = [&](int j, int k) { return base + static_cast<std::uint32_t>(j * (nr + 1) + k); };
    auto F = [&](int j, int k) { return base + static_cast<std::uint32_t>(per_side + j * (nr + 1) + k); };
    // Orientation from e_r × e_θ = e_x, e_θ × e_x = e_r, e_x × e_r = e_θ (cylindrical frame about +x).
    for (int j = 0; j < nth; ++j) {
        for (int k = 0; k < nr; ++k) {
            add_quad(m, {B(j, k), B(j + 1, k), B(j + 1, k + 1), B(j, k + 1)});  // back face, -e_x
            add_quad(m, {F(j, k), F(j, k + 1), F(j + 1, k + 1), F(j + 1, k)});  // front face, +e_x
        }
        add_quad(m, {B(j, nr), B(j + 1, nr), F(j + 1, nr), F(j, nr)});  // outer rim, +e_r
        add_quad(m, {B(j, 0), F(j, 0), F(j + 1, 0), B(j + 1, 0)});      // inner rim, -e_r
    }
    for (int k = 0; k < nr; ++k) {
        add_quad(m, {B(0, k), B(0, k + 1), F(0, k + 1), F(0, k)});          // start face, -e_θ
        add_quad(m, {B(nth, k), F(nth, k), F(nth, k + 1), B(nth, k + 1)});  // end face, +e_θ
    }
}

}  // namespace

double pitch_at(const ScrewParams& p, double tau) { return p.pitch + (end_pitch(p) - p.pitch) * tau / p.turns; }

double flight_centre_x(const ScrewParams& p, double theta) {
    // x_c = x0 + start + ∫_0^τ p(τ') dτ' with p linear in τ.
    const double tau = theta / (2.0 * pi);
    return p.x0 + p.flight_start + p.pitch * tau + (end_pitch(p) - p.pitch) * tau * tau / (2.0 * p.turns);
}

void check_screw(const ScrewParams& p) {
    if (!(p.shaft_radius > 0)) bad("shaft_radius", "must be > 0", "give the shaft radius in m");
    if (!(p.flight_radius > p.shaft_radius))
        bad("flight_radius", "must exceed shaft_radius", "the flight reaches from the shaft to R_f > R_s");
    if (!(p.shaft_length > 0)) bad("shaft_length", "must be > 0", "give the shaft length in m");
    if (!(p.pitch > 0) || p.pitch_end < 0)
        bad("pitch", "pitch and pitch_end must be > 0", "pitch_end = 0 means constant");
    if (!(p.turns > 0)) bad("turns", "must be > 0", "flight length in turns, e.g. 3");
    if (p.starts != 1 && p.starts != 2) bad("starts", "must be 1 or 2", "single or double start flight");
    const double p_min = std::min(p.pitch, end_pitch(p));
    if (!(p.flight_thickness > 0 && p.flight_thickness < p_min / p.starts))
        bad("flight_thickness",
            "must be > 0 and below the smallest pitch / starts (" + std::to_string(p_min / p.starts) +
                " m), or neighbouring flight turns overlap",
            "reduce flight_thickness (measured along the axis) or increase the pitch");
    const double x_lo = flight_centre_x(p, 0.0) - 0.5 * p.flight_thickness;
    const double x_hi = flight_centre_x(p, 2.0 * pi * p.turns) + 0.5 * p.flight_thickness;
    if (!(x_lo > p.x0 && x_hi < p.x0 + p.shaft_length))
        bad("flight_start",
            "the flight spans x = [" + std::to_string(x_lo) + ", " + std::to_string(x_hi) +
                "] m, not strictly inside the shaft [" + std::to_string(p.x0) + ", " +
                std::to_string(p.x0 + p.shaft_length) + "] m",
            "increase shaft_length or flight_start, or reduce turns/pitch");
    if (p.segments_per_turn < 8 || p.radial_segments < 1 || p.shaft_segments < 8 || p.shaft_axial_segments < 1)
        bad("segments_per_turn", "resolution too low",
            "use segments_per_turn >= 8, radial_segments >= 1, "
            "shaft_segments >= 8, shaft_axial_segments >= 1");
}

GeneratedMesh generate_screw(const ScrewParams& p) {
    check_screw(p);
    const TriangleMesh shaft = shaft_mesh(p);
    TriangleMesh flights;
    flights.name = "flight";
    // Bury the inner rim well inside the shaft polygon (inscribed radius R_s cos(π/n_s)).
    const double r_in = 0.98 * p.shaft_radius * std::cos(pi / p.shaft_segments);
    for (int s = 0; s < p.starts; ++s) add_flight(flights, p, s, r_in);

    GeneratedMesh g;
    try {
        g.mesh = detail::boolean_union(shaft, flights);
    } catch (const std::exception& e) {
        bad("segments_per_turn", std::string("could not unite shaft and flight: ") + e.what(),
            "change the resolution slightly (segments_per_turn, shaft_segments)");
    }
    g.mesh.name = "screw";
    ValidationOptions opt;
    opt.check_self_intersection = false;
    g.closed = validate_mesh(g.mesh, opt).closed();
    g.mesh_volume = signed_volume(g.mesh);
    const double R2 = p.shaft_radius * p.shaft_radius, Rf2 = p.flight_radius * p.flight_radius;
    // Flight volume ∫∫∫ r dr dθ dx = t θ_max (R_f² - R_s²)/2 for any pitch law (dx spans t at every θ).
    g.exact_volume = pi * R2 * p.shaft_length + p.starts * p.turns * p.flight_thickness * pi * (Rf2 - R2);
    g.chord_sagitta = std::max(p.shaft_radius * (1.0 - std::cos(pi / p.shaft_segments)),
                               p.flight_radius * (1.0 - std::cos(pi / p.segments_per_turn)));
    g.max_deviation = max_sampled_deviation(g.mesh, [&](const Vec3& x) { return screw_signed_distance(p, x); });
    return g;
}

}  // namespace screwdem::geometry
