#pragma once
// A two-body impact rig for the Chung & Ooi (2011) benchmarks: a ParticleStore with one or two
// spheres, the engine's own force loops (pair loop over a one-pair list, box floor at z = 0) and
// velocity Verlet for translation and rotation (the scheme of LIGGGHTS fix nve/sphere):
//   v += F/m Δt/2, ω += T/I Δt/2, x += v Δt, forces at the new positions, v += F/m Δt/2, ω += T/I Δt/2.
// The normal impulse ratio Ĵ(e) = ∫|F_n| dt / (m* v_n0) of the Hertz-Tsuji law, which sets the
// friction impulse in gross sliding, comes from an independent RK4 integration of the
// non-dimensional normal equation (no engine code).

#include <cmath>
#include <limits>

#include "screwdem/contact/pair_forces.hpp"
#include "screwdem/contact/wall_forces.hpp"
#include "screwdem/core/constants.hpp"

namespace rig {

using namespace screwdem;
using namespace screwdem::contact;

/// Material row of the Chung & Ooi README.
struct Mat {
    double E, nu, rho;
};

inline contact::Material spec(const char* name, const Mat& m) {
    contact::Material s;
    s.name = name;
    s.youngs_modulus = m.E;
    s.poisson_ratio = m.nu;
    s.density = m.rho;
    return s;
}

/// Two particles (slots 0, 1) or one particle above the floor z = 0 (rigid or of a given material).
struct Rig {
    particles::ParticleStore store;
    domain::Box box;
    neighbour::NeighbourList list;
    PairHistory pair_history;
    WallHistory wall_history;
    ForceScratch scratch;
    InteractionTable table;
    LawParams params;
    bool wall = false;

    /// Law L force evaluation of the current state.
    template <class L>
    void forces() {
        store.clear_forces();
        if (wall) compute_box_wall_forces<L>(store, box, 1, wall_history, table, params);
        else compute_pair_forces<L>({store, list, pair_history, table, box, params}, scratch);
    }

    /// One velocity-Verlet step.
    template <class L>
    void step() {
        const double h = 0.5 * params.dt;
        for (std::size_t i = 0; i < store.size(); ++i) {
            store.velocity[i] += store.force[i] * (h * store.inverse_mass[i]);
            store.angular_velocity[i] += store.torque[i] * (h * store.inverse_inertia[i]);
            store.position[i] += store.velocity[i] * params.dt;
        }
        forces<L>();
        for (std::size_t i = 0; i < store.size(); ++i) {
            store.velocity[i] += store.force[i] * (h * store.inverse_mass[i]);
            store.angular_velocity[i] += store.torque[i] * (h * store.inverse_inertia[i]);
        }
    }

    /// Current overlap [m] (pair or floor).
    double overlap() const {
        if (wall) return store.radius[0] - store.position[0].z;
        return store.radius[0] + store.radius[1] - norm(store.position[0] - store.position[1]);
    }
};

/// Sphere pair: material a for slot 0 and b for slot 1 (same material when b is empty), or one
/// sphere of material a on the floor of material b (rigid when b.E = ∞).
inline Rig make_rig(bool wall, const Mat& a, const Mat& b, double restitution, double friction) {
#ifdef SCREWDEM_HAVE_OPENMP
    omp_set_num_threads(1);  // two bodies: threads would only add barriers
#endif
    Rig r;
    r.wall = wall;
    r.box.lo = {-1e3, -1e3, 0};
    r.box.hi = {1e3, 1e3, 1e3};
    r.box.boundary = {domain::Boundary::open, domain::Boundary::open,
                      wall ? domain::Boundary::walls : domain::Boundary::open};
    // Names moved in, not assigned from literals: GCC 12 warns falsely (-Wrestrict, GCC bug 105329)
    // on an inlined assignment of a one-character literal.
    auto names = [](std::string a, std::string b) {
        contact::Interaction s;
        s.a = std::move(a);
        s.b = std::move(b);
        return s;
    };
    contact::Interaction aa = names("a", "a"), ab = names("a", "b"), bb = names("b", "b");
    for (auto* i : {&aa, &ab, &bb}) {
        i->restitution = restitution;
        i->friction = friction;
    }
    r.table = InteractionTable({spec("a", a), spec("b", b)}, {aa, ab, bb});
    r.list.offset = {0, 1, 1};
    r.list.partner = {1};
    r.params.half_overlap_lever = 1.0;
    return r;
}

/// Ĵ(e) = ∫|F_n| dt / (m* v0) and the restitution of the Hertz-Tsuji law (unclamped), by RK4 of
/// δ'' = -(4/3) δ^(3/2) + 2 sqrt(5/6) β sqrt(2) δ^(1/4) δ'  in units m* = Y* = R* = v0 = 1
/// (the law is scale invariant, so Ĵ depends on e only).
struct NormalImpulse {
    double impulse_ratio;
    double restitution;
};
inline NormalImpulse hertz_tsuji_impulse(double e) {
    const double l = std::log(e), beta = l / std::sqrt(l * l + pi * pi);
    auto force = [&](double d, double dd) {
        const double dp = d > 0 ? d : 0;
        return 4.0 / 3.0 * dp * std::sqrt(dp) - 2 * std::sqrt(5.0 / 6.0) * beta * std::sqrt(2 * std::sqrt(dp)) * dd;
    };
    double d = 0, v = 1, J = 0;
    const double h = 2e-5;
    for (int k = 0; k < 10000000; ++k) {
        // RK4 on (δ, δ', J) with J' = |F|.
        const double f1 = force(d, v);
        const double d2 = d + 0.5 * h * v, v2 = v - 0.5 * h * f1, f2 = force(d2, v2);
        const double d3 = d + 0.5 * h * v2, v3 = v - 0.5 * h * f2, f3 = force(d3, v3);
        const double d4 = d + h * v3, v4 = v - h * f3, f4 = force(d4, v4);
        const double dn = d + h / 6 * (v + 2 * v2 + 2 * v3 + v4);
        const double vn = v - h / 6 * (f1 + 2 * f2 + 2 * f3 + f4);
        const double Jn = J + h / 6 * (std::fabs(f1) + 2 * std::fabs(f2) + 2 * std::fabs(f3) + std::fabs(f4));
        if (k > 10 && dn <= 0) {  // separation: interpolate the crossing δ = 0 linearly
            const double s = d / (d - dn);
            return {J + s * (Jn - J), -(v + s * (vn - v))};
        }
        d = dn;
        v = vn;
        J = Jn;
    }
    return {std::numeric_limits<double>::quiet_NaN(), 0};
}

}  // namespace rig
