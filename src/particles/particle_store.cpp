#include "screwdem/particles/particle_store.hpp"

#include "screwdem/core/constants.hpp"

namespace screwdem::particles {

double sphere_mass(double radius, double density) { return 4.0 / 3.0 * pi * radius * radius * radius * density; }

std::size_t ParticleStore::add(std::uint64_t stable_id, const Vec3& x, const Vec3& v, const Vec3& w, double r,
                               double density, std::uint32_t material_index) {
    const double m = sphere_mass(r, density);
    const double I = 0.4 * m * r * r;  // solid sphere
    position.push_back(x);
    velocity.push_back(v);
    angular_velocity.push_back(w);
    force.push_back({});
    torque.push_back({});
    radius.push_back(r);
    mass.push_back(m);
    inverse_mass.push_back(1.0 / m);
    inertia.push_back(I);
    inverse_inertia.push_back(1.0 / I);
    material.push_back(material_index);
    id.push_back(stable_id);
    return size() - 1;
}

namespace {
template <class T>
void move_last_into(std::vector<T>& a, std::size_t slot) {
    a[slot] = a.back();
    a.pop_back();
}
template <class T>
void apply_order(std::vector<T>& a, const std::vector<std::uint32_t>& order) {
    std::vector<T> b(a.size());
    for (std::size_t k = 0; k < order.size(); ++k) b[k] = a[order[k]];
    a.swap(b);
}
}  // namespace

void ParticleStore::swap_remove(std::size_t slot) {
    move_last_into(position, slot);
    move_last_into(velocity, slot);
    move_last_into(angular_velocity, slot);
    move_last_into(force, slot);
    move_last_into(torque, slot);
    move_last_into(radius, slot);
    move_last_into(mass, slot);
    move_last_into(inverse_mass, slot);
    move_last_into(inertia, slot);
    move_last_into(inverse_inertia, slot);
    move_last_into(material, slot);
    move_last_into(id, slot);
}

void ParticleStore::permute(const std::vector<std::uint32_t>& order) {
    apply_order(position, order);
    apply_order(velocity, order);
    apply_order(angular_velocity, order);
    apply_order(force, order);
    apply_order(torque, order);
    apply_order(radius, order);
    apply_order(mass, order);
    apply_order(inverse_mass, order);
    apply_order(inertia, order);
    apply_order(inverse_inertia, order);
    apply_order(material, order);
    apply_order(id, order);
}

void ParticleStore::reserve(std::size_t n) {
    position.reserve(n);
    velocity.reserve(n);
    angular_velocity.reserve(n);
    force.reserve(n);
    torque.reserve(n);
    radius.reserve(n);
    mass.reserve(n);
    inverse_mass.reserve(n);
    inertia.reserve(n);
    inverse_inertia.reserve(n);
    material.reserve(n);
    id.reserve(n);
}

void ParticleStore::clear_forces() {
    const std::size_t n = size();
    for (std::size_t i = 0; i < n; ++i) {
        force[i] = {};
        torque[i] = {};
    }
}

}  // namespace screwdem::particles
