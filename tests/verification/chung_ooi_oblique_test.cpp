// Chung & Ooi (2011) tests 4-6: oblique impacts of a sphere on a plane with friction, in the gross
// sliding regime, against rigid-body impulse theory (Maw, Barber & Fawcett 1976; Wu, Thornton &
// Li 2003).
//
// Derivation. Sphere of mass m, radius R, I = (2/5) m R², normal speed v_n, tangential centre
// speed v_t0 (along +x) and spin ω_y0 on the floor z = 0. The velocity of the contact point is
// v_c = v_t - ω_y c (c = lever arm). If the contact slides throughout (v_c keeps its sign), the
// friction force is -μ|F_n| along x at every instant, so with the normal impulse
// J_n = ∫|F_n| dt = Ĵ m v_n:
//   Δv_t = -μ Ĵ v_n,   Δω_y = +μ Ĵ m v_n c / I = (5/2) μ Ĵ v_n / R  (for c = R),
//   Δv_c = Δv_t - R Δω_y = -(7/2) μ Ĵ v_n.
// Gross sliding holds while |v_c0| > (7/2) μ Ĵ v_n. For an elastic impact Ĵ = 1 + e = 2 and this
// is the classical tan θ > 7μ/2 (1+e). For the damped Hertz-Tsuji law Ĵ = ∫|F_n| dt/(m v_n) is
// not 1 + e, because the unclamped force turns slightly attractive (F_n < 0) at the end of the
// contact: Ĵ(0.5) = 1.6006, not 1.5 (impact_rig.hpp, RK4). The paper's test-6 curve
// 1 - 3.5 μ (1+e) v_n / v_c0 is therefore 1 - 3.5 μ Ĵ v_n / v_c0 for our (LIGGGHTS) variant.
// Variants: incremental spring projected on the tangent plane, Coulomb cap with reset,
// tangential damping while sticking (LIGGGHTS; it is zero for e = 1, tests 4, 5), lever arm R
// (tests 4, 5: so that c = R exactly) and R - δ/2 (test 6, the default; δ/2R < 0.1% here).
// Test 6 (e = 0.5) is asserted with tangential damping off; see the comment there.
#include <gtest/gtest.h>

#include <cmath>

#include "impact_rig.hpp"

using namespace rig;

namespace {

using Friction = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

struct Rebound {
    double v_t, v_n, omega;  // centre tangential velocity, normal velocity, ω_y after separation
};

/// Sphere on the floor: runs one contact with dt = t_H / 2000.
Rebound run_oblique(const Mat& mat, double R, double e, double mu, double v_n, double v_t, double omega, double lever,
                    double tangential_damping = 1.0) {
    Rig r = make_rig(true, mat, mat, e, mu);
    r.params.half_overlap_lever = lever;
    r.params.tangential_damping = tangential_damping;
    r.store.add(0, {0, 0, R + 1e-9}, {v_t, 0, -v_n}, {0, omega, 0}, R, mat.rho, 0);
    r.wall_history.prepare<Friction>(box_faces);
    const double y = mat.E / (2 * (1 - mat.nu * mat.nu));
    const double m = r.store.mass[0];
    r.params.dt = 2.868 * std::pow(m * m / (R * y * y * v_n), 0.2) / 2000;
    r.forces<Friction>();
    bool touched = false;
    for (int k = 0; k < 100000; ++k) {
        r.step<Friction>();
        if (r.overlap() > 0) touched = true;
        if (touched && r.overlap() <= 0) break;
    }
    return {r.store.velocity[0].x, r.store.velocity[0].z, r.store.angular_velocity[0].y};
}

}  // namespace

TEST(ChungOoi, Test4_ObliqueImpactGrossSliding) {
    // Alumina sphere R = 2.5 mm at 3.9 m/s, μ = 0.092, e = 1: sliding for θ > atan(7μ) = 32.8°.
    const Mat alumina{3.8e11, 0.23, 4000};
    const double R = 2.5e-3, V = 3.9, mu = 0.092, J = 2.0;
    for (double deg : {40.0, 50.0, 60.0, 70.0, 80.0}) {
        const double th = deg * screwdem::pi / 180, vn = V * std::cos(th), vt = V * std::sin(th);
        const Rebound b = run_oblique(alumina, R, 1.0, mu, vn, vt, 0.0, 0.0);
        const double vt_theory = vt - mu * J * vn, w_theory = 2.5 * mu * J * vn / R;
        EXPECT_NEAR(b.v_t / vt_theory, 1.0, 2e-3) << deg;  // tighter than the 1% asked: exact in gross sliding
        EXPECT_NEAR(b.omega / w_theory, 1.0, 2e-3) << deg;
        EXPECT_NEAR(b.v_n / vn, 1.0, 1e-3) << deg;
        std::printf("[test4] theta %4.1f  v_t'/v_t0 %.5f (theory %.5f)  omega' %.4f (theory %.4f) rad/s\n", deg,
                    b.v_t / vt, vt_theory / vt, b.omega, w_theory);
    }
}

TEST(ChungOoi, Test5_SmallSphereVaryingTangentialSpeed) {
    // R = 10 µm, v_n = 5 m/s, μ = 0.3, elastic; ψ = v_t0 / (μ (1+e) v_n) > 7/2 slides throughout.
    // Normalised rebound: v_t'/v_t0 = 1 - 1/ψ, ω' R / (μ (1+e) v_n) = 5/2.
    const double R = 1e-5, vn = 5.0, mu = 0.3;
    for (const auto& [name, mat] :
         {std::pair{"steel", Mat{2.08e11, 0.30, 7850}}, std::pair{"polyethylene", Mat{1.0e9, 0.40, 1400}}}) {
        for (double psi : {4.0, 6.0, 10.0}) {
            const double vt = psi * mu * 2 * vn;
            const Rebound b = run_oblique(mat, R, 1.0, mu, vn, vt, 0.0, 0.0);
            EXPECT_NEAR(b.v_t / vt, 1 - 1 / psi, 0.01 * (1 - 1 / psi)) << name << " psi " << psi;
            EXPECT_NEAR(b.omega * R / (mu * 2 * vn), 2.5, 0.025) << name << " psi " << psi;
            std::printf("[test5] %s psi %4.1f  v_t'/v_t0 %.5f (theory %.5f)  w'R/(mu(1+e)v_n) %.5f (2.5)\n", name, psi,
                        b.v_t / vt, 1 - 1 / psi, b.omega * R / (mu * 2 * vn));
        }
    }
}

TEST(ChungOoi, Test6_SpinOnlyImpact) {
    // R = 0.1 m, v_n = 0.2 m/s, spin only, μ = 0.4, e = 0.5. Contact-point speed v_c0 = -ω_y0 R.
    const double R = 0.1, vn = 0.2, mu = 0.4, e = 0.5;
    const NormalImpulse ni = hertz_tsuji_impulse(e);
    EXPECT_NEAR(ni.impulse_ratio, 1.6006, 2e-4);  // scipy solve_ivp (rtol 1e-11) gave 1.600566
    for (const auto& [name, mat] :
         {std::pair{"aluminium", Mat{7.0e10, 0.33, 2700}}, std::pair{"nylon", Mat{2.5e9, 0.40, 1000}}}) {
        for (double x : {1.5, 2.0, 4.0}) {  // v_c0 in units of 3.5 μ (1+e) v_n
            const double vc0 = x * 3.5 * mu * (1 + e) * vn;
            const double theory = 1 - 3.5 * mu * ni.impulse_ratio * vn / vc0;
            // Without tangential damping the friction force is exactly μ|F_n| once sliding.
            const Rebound b = run_oblique(mat, R, e, mu, vn, 0.0, -vc0 / R, 1.0, 0.0);
            const double vc = b.v_t - b.omega * R;
            // Compare the change of slip (the friction impulse), 1 - v_c'/v_c0, within 1%.
            EXPECT_NEAR((1 - vc / vc0) / (1 - theory), 1.0, 0.01) << name << " x " << x;
            // LIGGGHTS variant (damping while sticking): the Coulomb test looks at the spring force
            // only, so early in the contact, when k_t ξ ~ t^(3/2) is still below μ|F_n| ~ t^(1/4),
            // the damping force γ_t v_t exceeds the Coulomb limit several times over; the slip is
            // then braked more than impulse theory allows. Measured, not a pass criterion beyond
            // its sign: the extra braking must be positive.
            const Rebound l = run_oblique(mat, R, e, mu, vn, 0.0, -vc0 / R, 1.0, 1.0);
            const double vl = l.v_t - l.omega * R;
            EXPECT_LT(vl / vc0, theory) << name << " x " << x;
            std::printf(
                "[test6] %s v_c0 %.4f  v_c'/v_c0 %.5f undamped, %.5f LIGGGHTS-damped "
                "(theory with J=%.4f: %.5f; with 1+e: %.5f)\n",
                name, vc0, vc / vc0, vl / vc0, ni.impulse_ratio, theory, 1 - 3.5 * mu * (1 + e) * vn / vc0);
        }
    }
}
