// Hard case 2 of issue 3: high-speed impact of a stiff bead on a thin flight (0.5 mm = R/3 thick
// along the axis): on the flat face near the rim, on the rim edge, and on the corner vertex of the
// flight start (cases/stability/impact_edge.toml, impact_vertex.toml). No tunnelling: the bead
// ends on the side it came from and its centre never enters the exact screw solid.
//
// Speed. Largest speed the time step allows: (i) dt must not exceed the engine's stability limit
// for that impact speed, 0.2 t_c(v) (Hertz contact time, t_c ∝ v^(-1/5): Johnson, Contact
// Mechanics, 1985, §11.4), and
// (ii) the bead may move at most one Verlet skin per step, 0.2 R (default skin 0.1 d): the contact
// lists hold every triangle within R + skin when built, so a faster bead could skip a triangle in
// the step after a rebuild. Both hold with equality for v dt = 0.2 R, dt = 0.2 t_c(v):
//   v^(4/5) = R / (t_c(v0) v0^(1/5))  (t_c(v0) reported by the engine at v0).
// At these settings the Hertz peak overlap is δ_max = v t_c / 2.94 ≈ 0.34 R (Johnson 1985 §11.4:
// t_c = 2.94 δ_max / v; equation number not checked), so the centre should stay ≈ 0.66 R from the
// surface (a bit more: the wall contact, with full mass and radius, lasts longer than the pair's).
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>

#include "screwdem/geometry/screw.hpp"
#include "screwdem/sim/simulation.hpp"
#include "stability_support.hpp"

using namespace screwdem;
using namespace screwdem::stability_test;

namespace {

/// The exact screw of the impact cases (keep in sync with the files).
geometry::ScrewParams impact_screw() {
    geometry::ScrewParams p;
    p.x0 = 0.0;
    p.shaft_radius = 0.008;
    p.shaft_length = 0.06;
    p.flight_radius = 0.024;
    p.pitch = 0.05;
    p.flight_thickness = 0.0005;
    p.turns = 1.0;
    p.flight_start = 0.009;
    p.segments_per_turn = 64;
    return p;
}

struct Shot {
    const char* name;
    const char* case_file;
    Vec3 target;  ///< point of the exact surface aimed at [m]
    Vec3 u;       ///< unit vector from the target towards the start (the side it comes from)
};

struct ShotResult {
    double speed = 0, dt = 0, limit = 0, min_distance = 1e300, max_overlap = 0, end_side = 0, end_normal_speed = 0;
};

ShotResult fire(const Shot& shot) {
    const double R = 0.0015;
    // Time scales at the case's reference speed, then the speed where both limits meet.
    double v0, tc0, tr;
    {
        const auto sc = load_stability_case(shot.case_file);
        sim::Simulation probe(sc, 1);
        v0 = sc.time.max_impact_speed;
        tc0 = probe.time_scales().contact_time;
        tr = probe.time_scales().rayleigh_time;
    }
    double v = std::pow(R / (tc0 * std::pow(v0, 0.2)), 1.25);
    if (0.2 * tc0 * std::pow(v0 / v, 0.2) > 0.5 * tr) v = 0.2 * R / (0.5 * tr);  // Rayleigh-limited instead
    const double dt = 0.999 * 0.2 * R / v;  // 0.1 % below the limit against rounding
    char buf[2][64];
    std::snprintf(buf[0], sizeof buf[0], "time.max_impact_speed=%.17g", v);
    std::snprintf(buf[1], sizeof buf[1], "time.dt=%.17g", dt);
    // The shot is stepped here, not run: no outputs (their intervals could fall below this dt).
    const auto sc = load_stability_case(shot.case_file,
                                        {buf[0], buf[1], "output.snapshot_interval=0", "output.timeseries_interval=0"});
    sim::Simulation s(sc, 1);  // throws if dt were above the stability limit at v
    ShotResult r;
    r.speed = v;
    r.dt = s.dt();
    r.limit = s.time_scales().stability_limit;

    auto& ps = s.mutable_particles();
    const Vec3 start = shot.target + shot.u * (1.5 * R);
    ps.position[0] = start;
    ps.velocity[0] = shot.u * (-v);
    ps.angular_velocity[0] = {};
    s.invalidate_neighbours();
    const auto p = impact_screw();
    // 2.5 steps to contact, ~6-8 in contact, then out: 60 steps leave it well clear.
    for (int k = 0; k < 60; ++k) {
        s.step();
        if (s.particles().size() != 1) return r;
        const Vec3 x = s.particles().position[0];
        r.min_distance = std::min(r.min_distance, geometry::screw_signed_distance(p, x));
        r.max_overlap = std::max(r.max_overlap, s.diagnostics().max_overlap_ratio);
    }
    r.end_side = dot(s.particles().position[0] - shot.target, shot.u);
    r.end_normal_speed = dot(s.particles().velocity[0], shot.u);
    return r;
}

}  // namespace

TEST(StabilityImpact, NoTunnellingThroughThinFlightFaceEdgeOrVertex) {
    const auto p = impact_screw();
    const double R = 0.0015;
    const double t = p.flight_thickness;
    const auto xc = [&](double th) { return geometry::flight_centre_x(p, th); };
    // Face: r = R_f - R/2 at psi = pi/2, shot along +x onto the +x face (x_c + t/2).
    const double pf = pi / 2, rf = p.flight_radius - 0.5 * R;
    // Edge: the +x rim edge at psi = pi/2 + pi/64 (mid-chord of the rim), at 45° (as impact_edge.toml).
    const double pe = pi / 2 + pi / 64;
    const Vec3 ue = normalized(Vec3{1.0, std::cos(pe), std::sin(pe)});
    const Shot shots[] = {
        {"face", "impact_edge.toml", {xc(pf) + t / 2, rf * std::cos(pf), rf * std::sin(pf)}, {1.0, 0.0, 0.0}},
        {"edge", "impact_edge.toml", {xc(pe) + t / 2, p.flight_radius * std::cos(pe), p.flight_radius * std::sin(pe)}, ue},
        {"vertex", "impact_vertex.toml", {xc(0.0) + t / 2, p.flight_radius, 0.0}, normalized(Vec3{1.0, 1.0, -1.0})},
    };
    for (const Shot& shot : shots) {
        // The target must lie on the exact surface (else the test would aim at nothing).
        ASSERT_LT(std::abs(geometry::screw_signed_distance(p, shot.target)), 1e-9) << shot.name;
        const auto r = fire(shot);
        std::printf(
            "[impact %s] v = %.4g m/s, dt = %.4g s (limit %.4g s), v dt / R = %.4f, max overlap/R %.4f, "
            "min centre distance to exact screw / R %.4f, end side %.4g m, end normal speed %.4g m/s\n",
            shot.name, r.speed, r.dt, r.limit, r.speed * r.dt / R, r.max_overlap, r.min_distance / R, r.end_side,
            r.end_normal_speed);
        EXPECT_GT(r.dt, 0.99 * r.limit) << shot.name << ": dt must be at the stability limit";
        EXPECT_NEAR(r.speed * r.dt / R, 0.2, 0.002) << shot.name;
        // No tunnelling: the centre never reaches the exact surface (a tunnelling bead crosses
        // the 0.5 mm flight, its centre passing through the solid) ...
        EXPECT_GT(r.min_distance, 0.0) << shot.name;
        // ... and it ends on the side it came from, moving away (bounced, e > 0).
        EXPECT_GT(r.end_side, R) << shot.name;
        EXPECT_GT(r.end_normal_speed, 0.0) << shot.name;
    }
}
