#pragma once
// Scenes shared by the reproducibility tests (in-process and through the CLI).

#include <string>

namespace screwdem::test_scenes {

/// The soft glass of the LIGGGHTS reference cases (E = 5 MPa, ν = 0.3, ρ = 2500 kg/m³).
inline const std::string soft_glass = R"([[materials]]
name = "glass"
youngs_modulus = 5e6
poisson_ratio = 0.3
density = 2500.0
)";

/// soft_glass and its glass-on-glass interaction (restitution 0.5) with friction `friction`.
inline std::string soft_glass_with_friction(const std::string& friction) {
    return soft_glass + "[[interactions]]\na = \"glass\"\nb = \"glass\"\nrestitution = 0.5\nfriction = " + friction +
           "\n";
}

/// Beads fed at a rate into a box with a floor; an outlet in one corner of the floor drains the
/// pile: insertions and removals change the slots every few steps. Runs to `end_time` [s].
inline std::string feed_and_drain(double end_time = 1.0) {
    return R"(
[domain]
lo = [0.0, 0.0, 0.0]
hi = [0.03, 0.03, 0.05]
boundary = "walls"
wall_material = "glass"
gravity = [0.0, 0.0, -9.81]
)" + soft_glass +
           R"([[interactions]]
a = "glass"
b = "glass"
restitution = 0.5
friction = 0.4
[[insertion]]
kind = "fill"
material = "glass"
size = { kind = "uniform", min_radius = 0.0015, max_radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.03, 0.03, 0.03] }
count = 150
seed = 4
[[insertion]]
kind = "rate"
material = "glass"
size = { kind = "uniform", min_radius = 0.0015, max_radius = 0.002 }
region = { kind = "box", lo = [0.0, 0.0, 0.035], hi = [0.03, 0.03, 0.05] }
mass_rate = 0.2
seed = 9
[[outlet]]
name = "corner"
region = { kind = "box", lo = [0.0, 0.0, 0.0], hi = [0.012, 0.012, 0.005] }
[time]
rayleigh_fraction = 0.2
end_time = )" +
           std::to_string(end_time) + "\n";
}

/// feed_and_drain with a level-controlled supply: the rate insertion (0.2 kg/s at most) refills
/// only while the box holds less than `level_mass` [kg] (level_region: the whole box).
inline std::string level_feed_and_drain(double end_time = 1.0, double level_mass = 0.010) {
    std::string text = feed_and_drain(end_time);
    const std::string key = "mass_rate = 0.2\n";
    text.insert(text.find(key) + key.size(),
                "level_mass = " + std::to_string(level_mass) +
                    "\nlevel_region = { kind = \"box\", lo = [0.0, 0.0, 0.0], hi = [0.03, 0.03, 0.05] }\n");
    return text;
}

}  // namespace screwdem::test_scenes
