#include "screwdem/contact/effects.hpp"

namespace screwdem::contact {

std::string Effects::describe() const {
    auto onoff = [](bool b) { return b ? "on" : "off"; };
    return std::string("friction ") + onoff(friction) + ", rolling " + onoff(rolling) + ", cohesion " +
           onoff(cohesion) + ", rotation " + onoff(rotation) + ", gravity " + onoff(gravity);
}

Effects effects_of(const LawChoice& contact, const InteractionTable& table, const Vec3& gravity) {
    Effects e;
    e.friction = table.max_friction() > 0.0;
    e.rolling = contact.rolling != RollingModel::none && table.max_rolling_friction() > 0.0;
    if (contact.cohesion == CohesionModel::simplified_jkr) e.cohesion = table.max_cohesion_energy_density() > 0.0;
    else if (contact.cohesion == CohesionModel::jkr) e.cohesion = table.max_surface_energy() > 0.0;
    e.rotation = e.friction || e.rolling;
    e.gravity = !(gravity == Vec3{});
    return e;
}

}  // namespace screwdem::contact
