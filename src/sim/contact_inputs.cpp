#include "contact_inputs.hpp"

#include <algorithm>
#include <string>
#include <vector>

namespace screwdem::sim {

namespace {

contact::NormalModel normal_of(scene::NormalModel m) {
    return m == scene::NormalModel::linear ? contact::NormalModel::linear : contact::NormalModel::hertz;
}

contact::TangentialSpring spring_of(scene::TangentialSpring t) {
    return t == scene::TangentialSpring::rescaled ? contact::TangentialSpring::rescaled
                                                  : contact::TangentialSpring::incremental;
}

contact::RollingModel rolling_of(scene::RollingModel r) {
    using R = contact::RollingModel;
    return r == scene::RollingModel::none              ? R::none
           : r == scene::RollingModel::constant_torque ? R::constant_torque
                                                       : R::elastic_plastic_spring_dashpot;
}

contact::CohesionModel cohesion_of(scene::CohesionModel c) {
    using C = contact::CohesionModel;
    return c == scene::CohesionModel::none             ? C::none
           : c == scene::CohesionModel::simplified_jkr ? C::simplified_jkr
                                                       : C::jkr;
}

std::vector<contact::Material> materials_of(const scene::Scene& s) {
    std::vector<contact::Material> out;
    for (const scene::MaterialSpec& m : s.materials)
        out.push_back({m.name, m.youngs_modulus, m.poisson_ratio, m.density, m.where});
    return out;
}

std::vector<contact::Interaction> interactions_of(const scene::Scene& s) {
    std::vector<contact::Interaction> out;
    for (const scene::InteractionSpec& i : s.interactions)
        out.push_back({i.a, i.b, i.restitution, i.friction, i.rolling_friction, i.rolling_damping,
                       i.cohesion_energy_density, i.surface_energy, i.normal_stiffness, i.tangential_stiffness_ratio,
                       i.where});
    return out;
}

std::vector<std::string> particle_materials(const scene::Scene& s) {
    std::vector<std::string> u;
    for (const auto& i : s.insertions) u.push_back(i.material);
    for (const auto& i : s.imports) u.push_back(i.material);
    u.erase(std::remove(u.begin(), u.end(), std::string{}), u.end());
    return u;
}

std::vector<std::string> wall_materials(const scene::Scene& s) {
    std::vector<std::string> u;
    for (const auto& m : s.meshes) u.push_back(m.material);
    bool walls = false;
    for (auto b : s.box.boundary) walls = walls || b == domain::Boundary::walls;
    if (walls && !s.wall_material.empty()) u.push_back(s.wall_material);
    u.erase(std::remove(u.begin(), u.end(), std::string{}), u.end());
    return u;
}

}  // namespace

contact::LawChoice law_choice_of(const scene::ContactSpec& contact) {
    return {normal_of(contact.normal), spring_of(contact.tangential_spring), rolling_of(contact.rolling),
            cohesion_of(contact.cohesion), contact.where};
}

contact::LawParams law_params_of(const scene::ContactSpec& contact, double dt) {
    contact::LawParams p;
    p.dt = dt;
    p.half_overlap_lever = contact.lever_arm == scene::LeverArm::radius_minus_half_overlap ? 1.0 : 0.0;
    p.tangential_damping = contact.tangential_damping ? 1.0 : 0.0;
    p.clamp_normal_force = contact.clamp_normal_force;
    return p;
}

contact::InteractionTable interaction_table_of(const scene::Scene& s) {
    return contact::InteractionTable(materials_of(s), interactions_of(s), particle_materials(s), wall_materials(s),
                                     s.source_file);
}

contact::Effects effects_of(const scene::Scene& s, const contact::InteractionTable& table) {
    return contact::effects_of(law_choice_of(s.contact), table, s.gravity);
}

}  // namespace screwdem::sim
