// Chung & Ooi (2011) tests 7 and 8: impacts of two free spheres with spin and friction.
//
// Impulse theory for two free spheres (masses m_1, m_2, radii R_1, R_2, I_k = (2/5) m_k R_k²)
// colliding along n with relative normal speed v_n and sliding throughout: the friction impulse
// J_t = μ Ĵ m* v_n (Ĵ = ∫|F_n| dt/(m* v_n), impact_rig.hpp) acts on 1 against its slip and on 2
// the opposite way, so
//   |Δv_k| = J_t / m_k,  |Δω_k| = (5/2) J_t / (m_k R_k) with the SAME torque vector on both
//   (T_1 = -c_1 n × F_t, T_2 = -c_2 n × F_t), and the slip changes by
//   Δv_c = J_t (1/m_1 + 1/m_2 + R_1²/I_1 + R_2²/I_2) = (7/2) J_t / m* = (7/2) μ Ĵ v_n.
// Test 7: identical spheres, opposite spins ω_1 = -ω_2 about the same axis normal to n give zero
// slip (v_c = n × (c ω_1 + c ω_2) = 0): no tangential force, spins unchanged, a purely normal
// impact. Same-sense spins ω_1 = ω_2 = Ω slip at 2RΩ; each spin drops by (5/2) J_t/(m R).
// Test 8 (consistency, the public set-ups disagree): sphere 1 spinning falls onto a free sphere
// 2 with R_2 = 5 R_1; the slip, both spins, and conservation of linear and angular momentum about
// the origin (exact for the lever arm R - δ/2, since c_1 + c_2 = |x_1 - x_2|).
// Variant: incremental projected spring, reset at the cap, unclamped F_n, lever R - δ/2, and NO
// tangential damping: with LIGGGHTS' damping while sticking the Coulomb test sees the spring force
// only, and early in the contact the damping force exceeds μ|F_n| (see chung_ooi_oblique_test.cpp,
// test 6), which brakes the slip about 10% more than impulse theory; docs/physics.md lists it.
#include <gtest/gtest.h>

#include <cmath>

#include "impact_rig.hpp"

using namespace rig;

namespace {

using Friction = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

const Mat aluminium{7.0e10, 0.33, 2700};

/// Runs the pair contact to separation with dt = t_H / 2000.
void run_pair(Rig& r, double v_n) {
    r.pair_history.prepare<Friction>(1);
    r.params.tangential_damping = 0.0;  // see the file comment
    const double m = 1 / (r.store.inverse_mass[0] + r.store.inverse_mass[1]);
    const double R = r.store.radius[0] * r.store.radius[1] / (r.store.radius[0] + r.store.radius[1]);
    const double y = r.table.pair(0, 0).youngs_eff;
    r.params.dt = 2.868 * std::pow(m * m / (R * y * y * v_n), 0.2) / 2000;
    r.forces<Friction>();
    bool touched = false;
    for (int k = 0; k < 100000; ++k) {
        r.step<Friction>();
        if (r.overlap() > 0) touched = true;
        if (touched && r.overlap() <= 0) break;
    }
}

screwdem::Vec3 angular_momentum(const Rig& r) {
    screwdem::Vec3 L;
    for (std::size_t i = 0; i < r.store.size(); ++i)
        L += cross(r.store.position[i], r.store.velocity[i] * r.store.mass[i]) +
             r.store.angular_velocity[i] * r.store.inertia[i];
    return L;
}

}  // namespace

TEST(ChungOoi, Test7_OppositeSpinsDoNotSlip) {
    // R = 0.1 m, 0.2 m/s each along x, spins ±Ω about z, μ = 0.4, e = 0.5.
    const double R = 0.1, v = 0.2, W = 20.0, e = 0.5;
    Rig r = make_rig(false, aluminium, aluminium, e, 0.4);
    r.store.add(0, {-R - 1e-8, 0, 0}, {v, 0, 0}, {0, 0, W}, R, aluminium.rho, 0);
    r.store.add(1, {R + 1e-8, 0, 0}, {-v, 0, 0}, {0, 0, -W}, R, aluminium.rho, 0);
    run_pair(r, 2 * v);
    EXPECT_NEAR(r.store.angular_velocity[0].z, W, 1e-9 * W);
    EXPECT_NEAR(r.store.angular_velocity[1].z, -W, 1e-9 * W);
    EXPECT_NEAR(r.store.velocity[0].y, 0.0, 1e-12);
    EXPECT_NEAR(-r.store.velocity[0].x / v, e, 0.01 * e);
}

TEST(ChungOoi, Test7_SameSenseSpinsSlide) {
    const double R = 0.1, v = 0.2, W = 20.0, e = 0.5, mu = 0.4;
    Rig r = make_rig(false, aluminium, aluminium, e, mu);
    r.store.add(0, {-R - 1e-8, 0, 0}, {v, 0, 0}, {0, 0, W}, R, aluminium.rho, 0);
    r.store.add(1, {R + 1e-8, 0, 0}, {-v, 0, 0}, {0, 0, W}, R, aluminium.rho, 0);
    const screwdem::Vec3 L0 = angular_momentum(r);
    run_pair(r, 2 * v);
    const double m = r.store.mass[0], m_eff = m / 2;
    const double J_t = mu * hertz_tsuji_impulse(e).impulse_ratio * m_eff * 2 * v;
    ASSERT_GT(2 * R * W, 3.5 * J_t / m_eff);  // slides throughout
    const double dw = 2.5 * J_t / (m * R);
    for (int k = 0; k < 2; ++k) EXPECT_NEAR(r.store.angular_velocity[k].z / (W - dw), 1.0, 0.01) << k;
    // Sphere 0's contact point (+x side) moves at +RΩ along y; friction pushes it to -y.
    EXPECT_NEAR(r.store.velocity[0].y / (-J_t / m), 1.0, 0.01);
    EXPECT_NEAR(r.store.velocity[1].y / (J_t / m), 1.0, 0.01);
    const screwdem::Vec3 L1 = angular_momentum(r);
    EXPECT_LT(norm(L1 - L0), 1e-10 * norm(L0));
    std::printf("[test7] same-sense omega' %.5f (theory %.5f) rad/s, v_y' %.6f (theory %.6f) m/s\n",
                r.store.angular_velocity[0].z, W - dw, r.store.velocity[0].y, -J_t / m);
}

TEST(ChungOoi, Test8_SpinningSphereOnLargerFreeSphere) {
    // Sphere 1: R_1 = 0.02 m, falling at 0.2 m/s with spin Ω about y onto sphere 2 (R_2 = 5 R_1, at
    // rest, free). Same material, μ = 0.4, e = 0.5.
    const double R1 = 0.02, R2 = 0.1, v = 0.2, W = 30.0, e = 0.5, mu = 0.4;
    Rig r = make_rig(false, aluminium, aluminium, e, mu);
    r.store.add(0, {0, 0, R1 + R2 + 1e-8}, {0, 0, -v}, {0, W, 0}, R1, aluminium.rho, 0);
    r.store.add(1, {0, 0, 0}, {}, {}, R2, aluminium.rho, 0);
    const screwdem::Vec3 L0 = angular_momentum(r);
    screwdem::Vec3 P0 = r.store.velocity[0] * r.store.mass[0];
    run_pair(r, v);
    const double m1 = r.store.mass[0], m2 = r.store.mass[1], m_eff = m1 * m2 / (m1 + m2);
    const double J_t = mu * hertz_tsuji_impulse(e).impulse_ratio * m_eff * v;
    // Contact point of 1 (below its centre) moves at v_c0 = -W R1 along x (ω_y × (-R e_z) = -ωR e_x).
    ASSERT_GT(W * R1, 3.5 * J_t / m_eff);  // slides throughout
    EXPECT_NEAR(r.store.angular_velocity[0].y / (W - 2.5 * J_t / (m1 * R1)), 1.0, 0.01);
    EXPECT_NEAR(r.store.angular_velocity[1].y / (-2.5 * J_t / (m2 * R2)), 1.0, 0.01);
    EXPECT_NEAR(r.store.velocity[0].x / (J_t / m1), 1.0, 0.01);
    EXPECT_NEAR(r.store.velocity[1].x / (-J_t / m2), 1.0, 0.01);
    const screwdem::Vec3 P1 = r.store.velocity[0] * m1 + r.store.velocity[1] * m2;
    EXPECT_LT(norm(P1 - P0), 1e-12 * norm(P0));
    EXPECT_LT(norm(angular_momentum(r) - L0), 1e-10 * norm(L0));
    std::printf("[test8] omega1' %.5f (theory %.5f), omega2' %.5f (theory %.5f) rad/s\n", r.store.angular_velocity[0].y,
                W - 2.5 * J_t / (m1 * R1), r.store.angular_velocity[1].y, -2.5 * J_t / (m2 * R2));
}
