#include "screwdem/integrate/velocity_verlet.hpp"

namespace screwdem::integrate {

// Loops are written over raw pointers with a fixed trip count so the compiler vectorises them and
// OpenMP can split them; each element is independent, so results do not depend on thread count.

void kick_translation(particles::ParticleStore& p, double half_dt, const Vec3& gravity) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
    Vec3* v = p.velocity.data();
    const Vec3* f = p.force.data();
    const double* im = p.inverse_mass.data();
    const Vec3 dv_g = gravity * half_dt;
#pragma omp parallel for schedule(static) if (n >= 8192)
    for (std::ptrdiff_t i = 0; i < n; ++i) v[i] += f[i] * (im[i] * half_dt) + dv_g;
}

void kick_translation(particles::ParticleStore& p, double half_dt) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
    Vec3* v = p.velocity.data();
    const Vec3* f = p.force.data();
    const double* im = p.inverse_mass.data();
#pragma omp parallel for schedule(static) if (n >= 8192)
    for (std::ptrdiff_t i = 0; i < n; ++i) v[i] += f[i] * (im[i] * half_dt);
}

void kick_rotation(particles::ParticleStore& p, double half_dt) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
    Vec3* w = p.angular_velocity.data();
    const Vec3* t = p.torque.data();
    const double* ii = p.inverse_inertia.data();
#pragma omp parallel for schedule(static) if (n >= 8192)
    for (std::ptrdiff_t i = 0; i < n; ++i) w[i] += t[i] * (ii[i] * half_dt);
}

void drift(particles::ParticleStore& p, double dt) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
    Vec3* x = p.position.data();
    const Vec3* v = p.velocity.data();
#pragma omp parallel for schedule(static) if (n >= 8192)
    for (std::ptrdiff_t i = 0; i < n; ++i) x[i] += v[i] * dt;
}

namespace {

template <bool Gravity, bool Rotation, bool Drift>
void fused(particles::ParticleStore& p, double half_dt, double dt, const Vec3& gravity) {
    const std::ptrdiff_t n = static_cast<std::ptrdiff_t>(p.size());
    Vec3* x = p.position.data();
    Vec3* v = p.velocity.data();
    Vec3* w = p.angular_velocity.data();
    const Vec3* f = p.force.data();
    const Vec3* t = p.torque.data();
    const double* im = p.inverse_mass.data();
    const double* ii = p.inverse_inertia.data();
    const Vec3 dv_g = gravity * half_dt;
#pragma omp parallel for schedule(static) if (n >= 8192)
    for (std::ptrdiff_t i = 0; i < n; ++i) {
        if constexpr (Gravity) v[i] += f[i] * (im[i] * half_dt) + dv_g;
        else v[i] += f[i] * (im[i] * half_dt);
        if constexpr (Rotation) w[i] += t[i] * (ii[i] * half_dt);
        if constexpr (Drift) x[i] += v[i] * dt;
    }
}

template <bool Drift>
void fused_dispatch(particles::ParticleStore& p, double half_dt, double dt, const Vec3& g, bool with_gravity,
                    bool with_rotation) {
    if (with_gravity) {
        if (with_rotation) fused<true, true, Drift>(p, half_dt, dt, g);
        else fused<true, false, Drift>(p, half_dt, dt, g);
    } else {
        if (with_rotation) fused<false, true, Drift>(p, half_dt, dt, g);
        else fused<false, false, Drift>(p, half_dt, dt, g);
    }
}

}  // namespace

void kick_drift(particles::ParticleStore& p, double half_dt, double dt, const Vec3& gravity, bool with_gravity,
                bool with_rotation) {
    fused_dispatch<true>(p, half_dt, dt, gravity, with_gravity, with_rotation);
}

void kick(particles::ParticleStore& p, double half_dt, const Vec3& gravity, bool with_gravity, bool with_rotation) {
    fused_dispatch<false>(p, half_dt, 0.0, gravity, with_gravity, with_rotation);
}

}  // namespace screwdem::integrate
