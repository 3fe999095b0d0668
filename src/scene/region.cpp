#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/scene/scene.hpp"

namespace screwdem::scene {

double Region::volume() const {
    if (kind == Kind::box) return (hi.x - lo.x) * (hi.y - lo.y) * (hi.z - lo.z);
    return pi * (radius * radius - inner_radius * inner_radius) * length;
}

}  // namespace screwdem::scene
