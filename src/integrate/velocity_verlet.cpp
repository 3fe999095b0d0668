#include "screwdem/integrate/velocity_verlet.hpp"

#include <cmath>
#include <limits>

#include "screwdem/core/parallel_thresholds.hpp"

namespace screwdem::integrate {

// Loops are written over raw pointers with a fixed trip count so the compiler vectorises them and
// OpenMP can split them; each element is independent, so results do not depend on thread count.

namespace {

/// body(i) for every slot i < n, split over the threads from parallel_min_integration_particles on.
template <class Body>
void for_each_particle(std::ptrdiff_t n, Body body) {
#pragma omp parallel for schedule(static) if (n >= \
                                              static_cast <std::ptrdiff_t>(core::parallel_min_integration_particles))
    for (std::ptrdiff_t i = 0; i < n; ++i) body(i);
}

std::ptrdiff_t count(const particles::ParticleStore& p) { return static_cast<std::ptrdiff_t>(p.size()); }

}  // namespace

void kick_translation(particles::ParticleStore& p, double half_dt, const Vec3& gravity) {
    Vec3* v = p.velocity.data();
    const Vec3* f = p.force.data();
    const double* im = p.inverse_mass.data();
    const Vec3 dv_g = gravity * half_dt;
    for_each_particle(count(p), [=](std::ptrdiff_t i) { v[i] += f[i] * (im[i] * half_dt) + dv_g; });
}

void kick_translation(particles::ParticleStore& p, double half_dt) {
    // Its own loop, not the one above with g = 0: adding a zero gravity term is not bit-neutral
    // (-0 + 0 = +0), and the fused kick without gravity adds none either.
    Vec3* v = p.velocity.data();
    const Vec3* f = p.force.data();
    const double* im = p.inverse_mass.data();
    for_each_particle(count(p), [=](std::ptrdiff_t i) { v[i] += f[i] * (im[i] * half_dt); });
}

void kick_rotation(particles::ParticleStore& p, double half_dt) {
    Vec3* w = p.angular_velocity.data();
    const Vec3* t = p.torque.data();
    const double* ii = p.inverse_inertia.data();
    for_each_particle(count(p), [=](std::ptrdiff_t i) { w[i] += t[i] * (ii[i] * half_dt); });
}

void drift(particles::ParticleStore& p, double dt) {
    Vec3* x = p.position.data();
    const Vec3* v = p.velocity.data();
    for_each_particle(count(p), [=](std::ptrdiff_t i) { x[i] += v[i] * dt; });
}

namespace {

template <bool Gravity, bool Rotation, bool Drift, bool Clear = false>
double fused(particles::ParticleStore& p, double half_dt, double dt, const Vec3& gravity) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
    Vec3* x = p.position.data();
    Vec3* v = p.velocity.data();
    Vec3* w = p.angular_velocity.data();
    Vec3* f = p.force.data();
    Vec3* t = p.torque.data();
    const double* im = p.inverse_mass.data();
    const double* ii = p.inverse_inertia.data();
    const Vec3 dv_g = gravity * half_dt;
    double max_v2 = 0.0;  // max is independent of the order: same for every thread count
    int not_finite = 0;
#pragma omp parallel for schedule(static) if (n >=                                                                    \
                                              static_cast <std::ptrdiff_t>(core::parallel_min_integration_particles)) \
    reduction(max                                                                                                     \
              : max_v2) reduction(|                                                                                   \
                                  : not_finite)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
        if constexpr (Gravity) v[i] += f[i] * (im[i] * half_dt) + dv_g;
        else v[i] += f[i] * (im[i] * half_dt);
        if constexpr (Rotation) w[i] += t[i] * (ii[i] * half_dt);
        if constexpr (Clear) {  // used: the next force evaluation starts from zero
            f[i] = Vec3{};
            if constexpr (Rotation) t[i] = Vec3{};
        }
        if constexpr (Drift) {
            x[i] += v[i] * dt;
            const double v2 = norm2(v[i]);
            max_v2 = v2 > max_v2 ? v2 : max_v2;
            not_finite |= !(v2 == v2);
        }
    }
    if (not_finite) return std::numeric_limits<double>::infinity();
    return std::sqrt(max_v2);
}

template <bool Drift, bool Clear = false>
double fused_dispatch(particles::ParticleStore& p, double half_dt, double dt, const Vec3& g, bool with_gravity,
                      bool with_rotation) {
    if (with_gravity)
        return with_rotation ? fused<true, true, Drift, Clear>(p, half_dt, dt, g)
                             : fused<true, false, Drift, Clear>(p, half_dt, dt, g);
    return with_rotation ? fused<false, true, Drift, Clear>(p, half_dt, dt, g)
                         : fused<false, false, Drift, Clear>(p, half_dt, dt, g);
}

}  // namespace

double kick_drift(particles::ParticleStore& p, double half_dt, double dt, const Vec3& gravity, bool with_gravity,
                  bool with_rotation, bool clear_forces) {
    return clear_forces ? fused_dispatch<true, true>(p, half_dt, dt, gravity, with_gravity, with_rotation)
                        : fused_dispatch<true>(p, half_dt, dt, gravity, with_gravity, with_rotation);
}

void kick(particles::ParticleStore& p, double half_dt, const Vec3& gravity, bool with_gravity, bool with_rotation) {
    fused_dispatch<false>(p, half_dt, 0.0, gravity, with_gravity, with_rotation);
}

}  // namespace screwdem::integrate
