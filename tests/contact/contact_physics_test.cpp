// Physics of a single contact: Newton's third law and angular momentum balance, the tangential
// history staying in the tangent plane, and the Coulomb limit with history reset.
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/core/constants.hpp"

using namespace screwdem;
using namespace screwdem::contact;

namespace {

PairCoefficients hertz_coefficients(double mu) {
    PairCoefficients c;
    c.youngs_eff = 2.747253e6;
    c.shear_eff = 5.656109e5;
    c.restitution = 0.5;
    c.beta = -0.2154538;
    c.friction = mu;
    c.defined = true;
    c.derive();
    return c;
}

using Law = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;

ContactState state(const Vec3& xi, const Vec3& xj, double ri, double rj, const Vec3& vrel, const Vec3& wi,
                   const Vec3& wj) {
    ContactState s;
    const Vec3 d = xi - xj;
    s.distance = norm(d);
    s.normal = d / s.distance;
    s.overlap = ri + rj - s.distance;
    s.relative_velocity = vrel;
    s.omega_i = wi;
    s.omega_j = wj;
    s.radius_i = ri;
    s.radius_j = rj;
    s.effective_radius = ri * rj / (ri + rj);
    s.effective_mass = 4e-5;
    return s;
}

}  // namespace

TEST(ContactPhysics, AngularMomentumBalanceWithHalfOverlapLever) {
    // Force F on i at x_i, -F on j at x_j, torques T_i, T_j: the total torque about the origin
    // x_i × F - x_j × F + T_i + T_j = (d - c_i - c_j) n × F_t vanishes when c_i + c_j = d, i.e.
    // for the lever arm R - δ/2. With lever R it is -δ n × F_t (checked to be that, not zero).
    std::mt19937_64 g(42);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int k = 0; k < 200; ++k) {
        const double ri = 2e-3 * (1 + 0.5 * U(g)), rj = 2e-3 * (1 + 0.5 * U(g));
        const Vec3 xj{U(g), U(g), U(g)};
        const Vec3 dir = normalized(Vec3{U(g), U(g), U(g)});
        const Vec3 xi = xj + dir * (ri + rj - 5e-5 * (1.1 + U(g)));
        const ContactState s = state(xi, xj, ri, rj, Vec3{U(g), U(g), U(g)}, Vec3{U(g), U(g), U(g)} * 100.0,
                                     Vec3{U(g), U(g), U(g)} * 100.0);
        for (double lambda : {1.0, 0.0}) {
            LawParams p;
            p.dt = 1e-5;
            p.half_overlap_lever = lambda;
            Vec3 xi_hist{};
            const ContactResult r = Law::evaluate(s, hertz_coefficients(0.5), p, &xi_hist, nullptr);
            const Vec3 total = cross(xi, r.force) - cross(xj, r.force) + r.torque_i + r.torque_j;
            const Vec3 f_t = r.force - s.normal * dot(r.force, s.normal);
            const Vec3 expected = lambda == 1.0 ? Vec3{} : cross(s.normal, f_t) * (-s.overlap);
            const double scale = norm(r.force) * (ri + rj) + norm(r.torque_i);
            EXPECT_LT(norm(total - expected), 1e-12 * scale) << "lambda " << lambda;
            if (lambda == 0.0) {
                EXPECT_GT(norm(expected), 1e-6 * norm(f_t) * s.overlap);
            }
            // Torques are those of the tangential force at the contact point: T_i = (-c_i n) × F_t.
            const double ci = ri - lambda * s.overlap / 2;
            EXPECT_LT(norm(r.torque_i - cross(s.normal * (-ci), f_t)), 1e-12 * (norm(r.torque_i) + 1e-30));
        }
    }
}

TEST(ContactPhysics, HistoryStaysInTheTangentPlane) {
    // After the update ξ·n = 0 for both spring variants; the incremental projection cannot grow
    // |ξ| beyond |ξ_old + v_t Δt|, the rescaled rotation keeps |ξ_old| before adding v_t Δt.
    std::mt19937_64 g(7);
    std::uniform_real_distribution<double> U(-1, 1);
    for (int k = 0; k < 100; ++k) {
        const Vec3 n = normalized(Vec3{U(g), U(g), U(g)});
        Vec3 v_t{U(g), U(g), U(g)};
        v_t -= n * dot(v_t, n);
        const Vec3 old{U(g) * 1e-5, U(g) * 1e-5, U(g) * 1e-5};  // from an older tangent plane
        Vec3 a = old, b = old;
        IncrementalProjection::update(a, n, v_t, 1e-6);
        RescaledRotation::update(b, n, v_t, 1e-6);
        const double scale = norm(old) + norm(v_t) * 1e-6;
        EXPECT_LT(std::fabs(dot(a, n)), 1e-14 * scale);
        EXPECT_LT(std::fabs(dot(b, n)), 1e-14 * scale);
        EXPECT_LE(norm(a), norm(old + v_t * 1e-6) * (1 + 1e-15));
        EXPECT_NEAR(norm(b - v_t * 1e-6), norm(old), 1e-14 * norm(old));
    }
}

TEST(ContactPhysics, CoulombCapAndReset) {
    // Equal spheres R = 2 mm, δ = 40 µm, steady sliding v_t = 0.5 m/s along x, normal along z.
    const double R = 2e-3, delta = 4e-5, mu = 0.3;
    const ContactState s = state(Vec3{0, 0, 2 * R - delta}, Vec3{}, R, R, Vec3{0.5, 0, 0}, Vec3{}, Vec3{});
    LawParams p;
    p.dt = 1e-5;
    const PairCoefficients c = hertz_coefficients(mu);
    Vec3 xi{};
    ContactResult r{};
    for (int k = 0; k < 50; ++k) r = Law::evaluate(s, c, p, &xi, nullptr);
    const double kt = 8 * c.shear_eff * std::sqrt(s.effective_radius * delta);
    const Vec3 f_t = r.force - s.normal * r.normal_force;
    // Sliding: |F_t| = μ|F_n| opposing the slip, and the spring is reset to k_t |ξ| = μ|F_n|.
    EXPECT_NEAR(norm(f_t), mu * std::fabs(r.normal_force), 1e-12 * norm(f_t));
    EXPECT_LT(f_t.x, 0.0);
    EXPECT_NEAR(kt * norm(xi), mu * std::fabs(r.normal_force), 1e-12 * norm(f_t));
    // Normal force: F_n = 4/3 Y* sqrt(R* δ) δ (v_n = 0, so no damping).
    EXPECT_NEAR(r.normal_force, 4.0 / 3.0 * c.youngs_eff * std::sqrt(s.effective_radius * delta) * delta,
                1e-12 * r.normal_force);

    // Sticking: a small displacement stays elastic, F_t = -k_t ξ - γ_t v_t.
    const ContactState slow = state(Vec3{0, 0, 2 * R - delta}, Vec3{}, R, R, Vec3{1e-3, 0, 0}, Vec3{}, Vec3{});
    Vec3 xs{};
    const ContactResult q = Law::evaluate(slow, c, p, &xs, nullptr);
    const double gt = -2 * std::sqrt(5.0 / 6.0) * c.beta * std::sqrt(kt * slow.effective_mass);
    EXPECT_NEAR(xs.x, 1e-3 * p.dt, 1e-20);
    EXPECT_NEAR(q.force.x, -kt * xs.x - gt * 1e-3, 1e-12 * std::fabs(q.force.x));
    EXPECT_LT(std::fabs(q.force.x), mu * q.normal_force);
}

TEST(ContactPhysics, CohesionForces) {
    PairCoefficients c = hertz_coefficients(0.0);
    c.cohesion_energy_density = 1e5;
    c.surface_energy = 0.05;
    // SJKR, equal spheres R: the surfaces intersect in a circle of radius² R² - (R - δ/2)² = Rδ - δ²/4.
    const double R = 2e-3, d = 4e-5;
    const ContactState s = state(Vec3{0, 0, 2 * R - d}, Vec3{}, R, R, Vec3{}, Vec3{}, Vec3{});
    NormalOutput no = HertzTsuji::evaluate(c, d, s.effective_radius, s.effective_mass, 0.0, false);
    EXPECT_NEAR(SimplifiedJKR::force(c, s, no), -1e5 * pi * (R * d - d * d / 4), 1e-9 * 1e5 * pi * R * d);
    // Sphere on a plane: radius² = R² - (R - δ)² = 2Rδ - δ².
    ContactState w = s;
    w.radius_j = 0.0;
    w.distance = R - d;
    EXPECT_NEAR(SimplifiedJKR::force(c, w, no), -1e5 * pi * (2 * R * d - d * d), 1e-9 * 1e5 * pi * R * d);
    // JKR at δ → 0+: F = -(4/3) π γ R* (= 8/9 of the pull-off force (3/2) π γ R*; Johnson 1985, §5.5).
    ContactState z = s;
    z.overlap = 1e-16;
    no = HertzTsuji::evaluate(c, z.overlap, z.effective_radius, z.effective_mass, 0.0, false);
    const double f0 = JKR::force(c, z, no) + no.force;
    EXPECT_NEAR(f0 / (-4.0 / 3.0 * pi * 0.05 * z.effective_radius), 1.0, 1e-6);
    // The JKR contact radius satisfies δ = a²/R* - sqrt(2πγa/Y*).
    const double a = JKR::contact_radius(c.youngs_eff, s.effective_radius, 0.05, d);
    EXPECT_NEAR(a * a / s.effective_radius - std::sqrt(2 * pi * 0.05 * a / c.youngs_eff), d, 1e-12 * d);
}
