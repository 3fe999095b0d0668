// Cross-variant test: every composed law, with the effects it leaves out, equals a plain,
// straightforward implementation of the general law (written here independently of the slot
// code, everything computed every time) with the coefficients of those effects set to zero.
// Sequences of steps exercise the history (sticking, sliding, rotating normals).
#include <gtest/gtest.h>

#include <cmath>
#include <random>

#include "screwdem/contact/contact_law.hpp"
#include "screwdem/core/constants.hpp"

using namespace screwdem;
using namespace screwdem::contact;

namespace {

struct RefOptions {
    bool hertz = true;
    bool rescaled = false;
    bool clamp = false;
    double lambda = 1.0;  // lever arm R - λ δ/2
    double damp_t = 1.0;  // tangential damping on/off
    int rolling = 0;      // 0 none (μ_r = 0), 1 constant torque, 2 EPSD
    int cohesion = 0;     // 0 none, 1 sjkr, 2 jkr
};

double jkr_radius_by_bisection(double Y, double R, double g, double delta) {
    double lo = std::cbrt(2 * pi * g * R * R / Y), hi = lo + std::sqrt(R * delta) + 1.0 * lo;
    for (int it = 0; it < 200; ++it) {
        const double a = 0.5 * (lo + hi);
        const double f = a * a / R - std::sqrt(2 * pi * g * a / Y) - delta;
        (f > 0 ? hi : lo) = a;
    }
    return 0.5 * (lo + hi);
}

ContactResult reference_law(const ContactState& s, const PairCoefficients& c, const RefOptions& o, double dt, Vec3& xi,
                            Vec3& mk) {
    const Vec3 n = s.normal;
    const double d = s.overlap, R = s.effective_radius, m = s.effective_mass;
    const double vn = dot(s.relative_velocity, n);
    double kn, gn, kt, gt;
    if (o.hertz) {
        const double a = std::sqrt(R * d);
        kn = 4.0 / 3.0 * c.youngs_eff * a;
        gn = 2 * std::sqrt(5.0 / 6.0) * (-c.beta) * std::sqrt(2 * c.youngs_eff * a * m);
        kt = 8 * c.shear_eff * a;
        gt = 2 * std::sqrt(5.0 / 6.0) * (-c.beta) * std::sqrt(kt * m);
    } else {
        kn = c.normal_stiffness;
        gn = 2 * (-c.beta) * std::sqrt(m * kn);
        kt = c.tangential_stiffness_ratio * kn;
        gt = 2 * (-c.beta) * std::sqrt(m * kt);
    }
    double fn = kn * d - gn * vn;
    if (o.clamp && fn < 0) fn = 0;
    if (o.cohesion == 1) {
        const double dist = s.radius_i + s.radius_j - d;
        const double ri = s.radius_i, rj = s.radius_j;
        const double a2 = (ri + rj - dist) * (dist + ri - rj) * (dist - ri + rj) * (dist + ri + rj) / (4 * dist * dist);
        fn -= c.cohesion_energy_density * pi * a2;
    } else if (o.cohesion == 2) {
        const double a = jkr_radius_by_bisection(c.youngs_eff, R, c.surface_energy, d);
        fn += 4 * c.youngs_eff * a * a * a / (3 * R) - std::sqrt(8 * pi * c.surface_energy * c.youngs_eff * a * a * a) -
              4.0 / 3.0 * c.youngs_eff * std::sqrt(R) * std::pow(d, 1.5);
    }
    ContactResult r;
    r.normal_force = fn;
    r.force = n * fn;
    const double ci = s.radius_i - o.lambda * d / 2, cj = s.radius_j - o.lambda * d / 2;
    const Vec3 vt = s.relative_velocity - n * vn + cross(n, s.omega_i * ci + s.omega_j * cj);
    if (o.rescaled) {
        const double len = norm(xi);
        Vec3 p = xi - n * dot(xi, n);
        if (norm(p) > 0) p = p * (len / norm(p));
        xi = p + vt * dt;
    } else {
        xi = xi + vt * dt;
        xi = xi - n * dot(xi, n);
    }
    Vec3 ft = xi * (-kt);
    const double cap = c.friction * std::fabs(fn);
    if (norm(ft) > cap) {
        ft = norm(xi) > 0 ? xi * (-cap / norm(xi)) : Vec3{};
        xi = ft * (-1.0 / kt);
    } else {
        ft = ft - vt * (o.damp_t * gt);
    }
    r.force = r.force + ft;
    r.torque_i = cross(n, ft) * (-ci);
    r.torque_j = cross(n, ft) * (-cj);
    Vec3 wr = s.omega_i - s.omega_j;
    wr = wr - n * dot(wr, n);
    Vec3 M;
    if (o.rolling == 1 && norm(wr) > 0) M = wr * (-c.rolling_friction * R * std::fabs(fn) / norm(wr));
    if (o.rolling == 2) {
        const double kr = 2.25 * kn * c.rolling_friction * c.rolling_friction * R * R;
        const double len = norm(mk);
        Vec3 q = mk - n * dot(mk, n);
        if (norm(q) > 0) q = q * (len / norm(q));
        mk = q - wr * (kr * dt);
        const double capr = c.rolling_friction * R * std::fabs(fn);
        if (norm(mk) >= capr) {
            if (norm(mk) > 0) mk = mk * (capr / norm(mk));
            M = mk;
        } else {
            M = mk - wr * (c.rolling_damping * 2 * std::sqrt(s.rolling_inertia * kr));
        }
    }
    r.torque_i = r.torque_i + M;
    r.torque_j = r.torque_j - M;
    return r;
}

PairCoefficients coefficients(double mu, double mu_r, double k_c, double gamma) {
    PairCoefficients c;
    const double E = 1e7, nu = 0.3;
    c.youngs_eff = 1 / (2 * (1 - nu * nu) / E);
    c.shear_eff = 1 / (4 * (2 - nu) * (1 + nu) / E);
    c.restitution = 0.4;
    c.beta = std::log(0.4) / std::sqrt(std::log(0.4) * std::log(0.4) + pi * pi);
    c.friction = mu;
    c.rolling_friction = mu_r;
    c.rolling_damping = 0.3;
    c.cohesion_energy_density = k_c;
    c.surface_energy = gamma;
    c.normal_stiffness = 2e3;
    c.tangential_stiffness_ratio = 2.0 / 7.0;
    c.defined = true;
    c.derive();
    return c;
}

Vec3 random_unit(std::mt19937_64& g) {
    std::normal_distribution<double> N;
    return normalized(Vec3{N(g), N(g), N(g)});
}

/// Runs `sequences` contacts of `steps` steps each through Law and the reference; returns the
/// largest relative difference of force, torques and histories.
template <class Law>
double max_difference(const PairCoefficients& c, const RefOptions& o, const LawParams& p, unsigned seed) {
    std::mt19937_64 g(seed);
    std::uniform_real_distribution<double> U(-1, 1), radius(1e-3, 3e-3), overlap(1e-6, 8e-5);
    double worst = 0;
    for (int seq = 0; seq < 40; ++seq) {
        ContactState s;
        s.radius_i = radius(g);
        s.radius_j = radius(g);
        s.effective_radius = s.radius_i * s.radius_j / (s.radius_i + s.radius_j);
        s.effective_mass = 2e-5;
        s.rolling_inertia = 1e-10;
        Vec3 n = random_unit(g);
        Vec3 xi_law, mk_law, xi_ref, mk_ref;
        const double speed = seq % 2 ? 0.01 : 1.0;  // slow: mostly sticking; fast: mostly sliding
        for (int step = 0; step < 25; ++step) {
            n = normalized(n + random_unit(g) * 0.05);  // rotating contact plane
            s.normal = n;
            s.overlap = overlap(g);
            s.distance = s.radius_i + s.radius_j - s.overlap;
            s.relative_velocity = Vec3{U(g), U(g), U(g)} * speed;
            s.omega_i = Vec3{U(g), U(g), U(g)} * (300 * speed);
            s.omega_j = Vec3{U(g), U(g), U(g)} * (300 * speed);
            const ContactResult a = Law::template evaluate<false>(s, c, p, &xi_law, &mk_law);
            const ContactResult b = reference_law(s, c, o, p.dt, xi_ref, mk_ref);
            auto rel = [](const Vec3& x, const Vec3& y, double scale) { return norm(x - y) / scale; };
            const double fs = norm(b.force) + 1e-30, ts = norm(b.torque_i) + norm(b.torque_j) + 1e-30;
            worst = std::max(worst, rel(a.force, b.force, fs));
            worst = std::max(worst, rel(a.torque_i, b.torque_i, ts));
            worst = std::max(worst, rel(a.torque_j, b.torque_j, ts));
            if (Law::needs_tangential_history) worst = std::max(worst, rel(xi_law, xi_ref, norm(xi_ref) + 1e-30));
            if (Law::needs_rolling_history) worst = std::max(worst, rel(mk_law, mk_ref, norm(mk_ref) + 1e-30));
        }
    }
    return worst;
}

LawParams params(double lambda = 1.0, bool clamp = false) {
    LawParams p;
    p.dt = 1e-5;
    p.half_overlap_lever = lambda;
    p.clamp_normal_force = clamp;
    return p;
}

constexpr double tol = 1e-9;  // rounding of ~25 dependent steps, far below any physics difference

}  // namespace

TEST(ReferenceLaw, FrictionlessHertzEqualsGeneralWithZeroCoefficients) {
    using L = ContactLaw<HertzTsuji, Frictionless, NoRolling, NoCohesion>;
    EXPECT_LT(max_difference<L>(coefficients(0, 0, 0, 0), RefOptions{}, params(), 1), tol);
    EXPECT_LT(max_difference<L>(coefficients(0, 0, 0, 0), RefOptions{.clamp = true}, params(1.0, true), 2), tol);
    // The general law itself, fed zero coefficients, gives the same forces (what bench/effects times).
    EXPECT_LT(max_difference<GeneralHertzLaw>(coefficients(0, 0, 0, 0), RefOptions{}, params(), 1), tol);
}

TEST(ReferenceLaw, MindlinVariantsEqualGeneralLaw) {
    using Inc = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, NoCohesion>;
    using Res = ContactLaw<HertzTsuji, MindlinHistory<RescaledRotation>, NoRolling, NoCohesion>;
    const auto c = coefficients(0.4, 0, 0, 0);
    EXPECT_LT(max_difference<Inc>(c, RefOptions{}, params(), 3), tol);
    EXPECT_LT(max_difference<Inc>(c, RefOptions{.lambda = 0.0}, params(0.0), 4), tol);
    EXPECT_LT(max_difference<Res>(c, RefOptions{.rescaled = true}, params(), 5), tol);
    LawParams undamped = params();
    undamped.tangential_damping = 0.0;
    EXPECT_LT(max_difference<Inc>(c, RefOptions{.damp_t = 0.0}, undamped, 6), tol);
    // The two spring variants differ (otherwise the variant switch would be untested).
    EXPECT_GT(max_difference<Res>(c, RefOptions{}, params(), 5), 1e-6);
}

TEST(ReferenceLaw, RollingAndCohesionSlotsEqualGeneralLaw) {
    using Ct = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, ConstantTorque, NoCohesion>;
    EXPECT_LT(max_difference<Ct>(coefficients(0.4, 0.1, 0, 0), RefOptions{.rolling = 1}, params(), 7), tol);
    EXPECT_LT(max_difference<GeneralHertzLaw>(coefficients(0.4, 0.1, 2e5, 0), RefOptions{.rolling = 2, .cohesion = 1},
                                              params(), 8),
              tol);
    using Jkr = ContactLaw<HertzTsuji, MindlinHistory<IncrementalProjection>, NoRolling, JKR>;
    EXPECT_LT(max_difference<Jkr>(coefficients(0.4, 0, 0, 0.05), RefOptions{.cohesion = 2}, params(), 9), 1e-8);
    // Frictionless + rolling (rotation without tangential history).
    using FrRoll = ContactLaw<HertzTsuji, Frictionless, ElasticPlasticSpringDashpot, NoCohesion>;
    EXPECT_LT(max_difference<FrRoll>(coefficients(0, 0.1, 0, 0), RefOptions{.rolling = 2}, params(), 10), tol);
}

TEST(ReferenceLaw, LinearSpringDashpotEqualsGeneralLaw) {
    using Lf = ContactLaw<LinearSpringDashpot, Frictionless, NoRolling, NoCohesion>;
    using Lm = ContactLaw<LinearSpringDashpot, MindlinHistory<IncrementalProjection>, NoRolling, SimplifiedJKR>;
    EXPECT_LT(max_difference<Lf>(coefficients(0, 0, 0, 0), RefOptions{.hertz = false}, params(), 11), tol);
    EXPECT_LT(max_difference<Lm>(coefficients(0.3, 0, 1e5, 0), RefOptions{.hertz = false, .cohesion = 1}, params(), 12),
              tol);
}
