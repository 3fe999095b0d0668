// Chung & Ooi (2011) tests 1-3: normal impacts against Hertz theory and the restitution.
//
// Hertz theory (Johnson 1985, §11.4). An elastic impact at relative normal speed v of bodies with
// effective mass m* and radius R* obeys m* δ'' = -(4/3) Y* sqrt(R*) δ^(3/2). Energy conservation
// ½ m* v² = (8/15) Y* sqrt(R*) δ_max^(5/2) gives
//   δ_max = (15 m* v² / (16 Y* sqrt(R*)))^(2/5),   F_max = (4/3) Y* sqrt(R*) δ_max^(3/2),
// and the duration t_c = 2 (δ_max / v) ∫_0^1 dx / sqrt(1 - x^(5/2)) = 2.9432 δ_max / v
//   = 2.868266 (m*² / (R* Y*² v))^(1/5)   (∫_0^1 dx/sqrt(1-x^(5/2)) = 1.471638, by quadrature).
// Pair of identical spheres: m* = m/2, R* = R/2, v = 2 × the speed of each, 1/Y* = 2(1-ν²)/E.
// Rigid wall (E_wall → ∞): m* = m, R* = R, Y* = E/(1-ν²).
// Test 3: the Hertz-Tsuji damping with β(e) gives a restitution that does not depend on the
// impact speed (the law is scale invariant); its value is derived independently by RK4 of the
// non-dimensional equation in impact_rig.hpp and equals e (the LIGGGHTS form is exact here).
// Variant: unclamped normal force (LIGGGHTS); the contact ends when δ returns to 0.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "impact_rig.hpp"

using namespace rig;

namespace {

using FrictionlessHertz = ContactLaw<HertzTsuji, screwdem::contact::Frictionless, NoRolling, NoCohesion>;

struct NormalImpact {
    double max_overlap, max_force, duration, rebound_speed;
};

/// Runs a head-on impact with dt = t_H / 2000 and measures the contact by interpolating the
/// overlap's zero crossings between steps.
template <class L>
NormalImpact run_normal(Rig& r, double speed_rel, double t_hertz) {
    r.params.dt = t_hertz / 2000;
    NormalImpact out{0, 0, 0, 0};
    double t = 0, t_start = -1, prev = r.overlap();
    r.forces<L>();
    for (int k = 0; k < 100000; ++k) {
        r.step<L>();
        t += r.params.dt;
        const double d = r.overlap();
        if (t_start < 0 && d > 0) t_start = t - r.params.dt * d / (d - prev);
        if (t_start >= 0) {
            out.max_overlap = std::max(out.max_overlap, d);
            out.max_force = std::max(out.max_force, std::fabs(r.store.force[0].x) + std::fabs(r.store.force[0].z));
            if (d <= 0) {
                out.duration = t - r.params.dt * d / (d - prev) - t_start;
                break;
            }
        }
        prev = d;
    }
    const screwdem::Vec3 v = r.wall ? r.store.velocity[0] : r.store.velocity[0] - r.store.velocity[1];
    out.rebound_speed = norm(v) / speed_rel;
    return out;
}

struct Theory {
    double max_overlap, max_force, duration;
};
Theory hertz(double m_eff, double r_eff, double y_eff, double v) {
    Theory t;
    t.max_overlap = std::pow(15 * m_eff * v * v / (16 * y_eff * std::sqrt(r_eff)), 0.4);
    t.max_force = 4.0 / 3.0 * y_eff * std::sqrt(r_eff) * std::pow(t.max_overlap, 1.5);
    t.duration = 2.868266 * std::pow(m_eff * m_eff / (r_eff * y_eff * y_eff * v), 0.2);
    return t;
}

void expect_hertz(const NormalImpact& m, const Theory& t, const char* what) {
    // The issue asks for 1%; Δt = t_H/2000 gives ~1e-5, so 1e-3 also catches percent-level
    // variant changes (clamping, lever arm, stiffness definitions).
    EXPECT_NEAR(m.max_overlap / t.max_overlap, 1.0, 1e-3) << what;
    EXPECT_NEAR(m.max_force / t.max_force, 1.0, 1e-3) << what;
    EXPECT_NEAR(m.duration / t.duration, 1.0, 1e-3) << what;
    EXPECT_NEAR(m.rebound_speed, 1.0, 1e-3) << what;  // elastic
    std::printf("[%s] delta_max %.5e (theory %.5e)  F_max %.5e (%.5e)  t_c %.5e (%.5e)\n", what, m.max_overlap,
                t.max_overlap, m.max_force, t.max_force, m.duration, t.duration);
}

}  // namespace

TEST(ChungOoi, Test1_HertzImpactOfIdenticalSpheres) {
    const double R = 0.01, v = 10.0;
    for (const auto& [name, mat] :
         {std::pair{"glass", Mat{4.8e10, 0.20, 2800}}, std::pair{"limestone", Mat{2.0e10, 0.25, 2500}}}) {
        Rig r = make_rig(false, mat, mat, 1.0, 0.0);
        const double gap = 1e-6;
        r.store.add(0, {-R - gap, 0, 0}, {v, 0, 0}, {}, R, mat.rho, 0);
        r.store.add(1, {R + gap, 0, 0}, {-v, 0, 0}, {}, R, mat.rho, 0);
        r.pair_history.prepare<FrictionlessHertz>(1);
        const double m = r.store.mass[0];
        const double y = mat.E / (2 * (1 - mat.nu * mat.nu));
        const Theory t = hertz(m / 2, R / 2, y, 2 * v);
        expect_hertz(run_normal<FrictionlessHertz>(r, 2 * v, t.duration), t, name);
    }
}

TEST(ChungOoi, Test2_SphereOnRigidPlane) {
    const double R = 0.1, v = 0.2, inf = std::numeric_limits<double>::infinity();
    for (const auto& [name, mat] :
         {std::pair{"aluminium", Mat{7.0e10, 0.30, 2699}}, std::pair{"magnesium", Mat{4.0e10, 0.35, 1800}}}) {
        Rig r = make_rig(true, mat, Mat{inf, mat.nu, 1.0}, 1.0, 0.0);
        r.store.add(0, {0, 0, R + 1e-7}, {0, 0, -v}, {}, R, mat.rho, 0);
        r.wall_history.prepare<FrictionlessHertz>(box_faces);
        const Theory t = hertz(r.store.mass[0], R, mat.E / (1 - mat.nu * mat.nu), v);
        expect_hertz(run_normal<FrictionlessHertz>(r, v, t.duration), t, name);
    }
}

TEST(ChungOoi, Test3_RestitutionOverTheRange) {
    const double R = 2.5e-3, v = 3.9;
    for (const auto& [name, mat] :
         {std::pair{"alumina", Mat{3.8e11, 0.23, 4000}}, std::pair{"cast iron", Mat{1.0e11, 0.25, 7000}}}) {
        for (double e = 0.1; e < 0.95; e += 0.1) {
            // The independent ODE solution first: the law's restitution is e (exact).
            EXPECT_NEAR(hertz_tsuji_impulse(e).restitution / e, 1.0, 1e-4);
            Rig r = make_rig(true, mat, mat, e, 0.0);
            r.store.add(0, {0, 0, R + 1e-7}, {0, 0, -v}, {}, R, mat.rho, 0);
            r.wall_history.prepare<FrictionlessHertz>(box_faces);
            const double y = mat.E / (2 * (1 - mat.nu * mat.nu));
            const double t_c = 2.868 * std::pow(r.store.mass[0] * r.store.mass[0] / (R * y * y * v), 0.2);
            const NormalImpact m = run_normal<FrictionlessHertz>(r, v, t_c);
            EXPECT_NEAR(m.rebound_speed / e, 1.0, 0.01) << name << " e=" << e;
            std::printf("[%s] e_in %.1f e_out %.5f\n", name, e, m.rebound_speed);
        }
    }
}

TEST(ChungOoi, Test3_LinearSpringDashpotRestitution) {
    // Linear law: m* δ'' + γ δ' + k δ = 0 with γ = -2β sqrt(m* k) is a damped oscillator of
    // damping ratio -β; δ returns to 0 after π/ω_d with speed ratio exp(-π ζ/sqrt(1-ζ²)) = e.
    using Linear = ContactLaw<LinearSpringDashpot, screwdem::contact::Frictionless, NoRolling, NoCohesion>;
    const Mat mat{3.8e11, 0.23, 4000};
    for (double e : {0.1, 0.5, 0.9}) {
        Rig r = make_rig(true, mat, mat, e, 0.0);
        // Names moved in, not assigned from literals (GCC 12's false -Wrestrict, as in impact_rig.hpp).
        auto linear_pair = [e](std::string a, std::string b) {
            contact::Interaction s;
            s.a = std::move(a);
            s.b = std::move(b);
            s.restitution = e;
            s.friction = 0;
            s.normal_stiffness = 1e6;
            return s;
        };
        r.table = InteractionTable({spec("a", mat), spec("b", mat)},
                                   {linear_pair("a", "a"), linear_pair("a", "b"), linear_pair("b", "b")});
        r.store.add(0, {0, 0, 2.5e-3 + 1e-7}, {0, 0, -1.0}, {}, 2.5e-3, mat.rho, 0);
        r.wall_history.prepare<Linear>(box_faces);
        const double t_c = linear_contact_time(r.store.mass[0], 1e6, e);
        const NormalImpact m = run_normal<Linear>(r, 1.0, t_c);
        EXPECT_NEAR(m.rebound_speed / e, 1.0, 0.01) << e;
        EXPECT_NEAR(m.duration / t_c, 1.0, 0.01) << e;
    }
}
