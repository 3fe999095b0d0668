#include "schema.hpp"

#include <stdexcept>

#include "screwdem/scene/load_case.hpp"

namespace screwdem::scene::detail {

namespace {

const std::vector<std::string> region_keys{"kind",     "lo",     "hi",           "axis_point",
                                           "axis_dir", "radius", "inner_radius", "length"};

std::vector<Section> make_sections() {
    return {
        {"",
         "the top level",
         {"title", "domain", "materials", "interactions", "contact", "insertion", "import", "outlet", "mesh", "cg",
          "time", "neighbour", "output"}},
        {"domain", "[domain]", {"lo", "hi", "boundary", "wall_material", "gravity"}},
        {"materials", "[[materials]]", {"name", "youngs_modulus", "poisson_ratio", "density"}},
        {"interactions",
         "[[interactions]]",
         {"a", "b", "restitution", "friction", "rolling_friction", "rolling_damping", "cohesion_energy_density",
          "surface_energy", "normal_stiffness", "tangential_stiffness_ratio"}},
        {"contact",
         "[contact]",
         {"normal", "tangential_spring", "lever_arm", "clamp_normal_force", "tangential_damping", "rolling", "cohesion"}},
        {"insertion",
         "[[insertion]]",
         {"kind", "method", "material", "size", "region", "count", "volume_fraction", "overlap_tolerance", "mass_rate",
          "start_time", "end_time", "level_mass", "level_region", "velocity", "seed"}},
        {"insertion.size",
         "the size table of [[insertion]]",
         {"kind", "radius", "radius2", "fraction2", "min_radius", "max_radius", "mean_radius", "sigma"}},
        {"insertion.region", "the region table of [[insertion]]", region_keys},
        {"insertion.level_region", "the level_region table of [[insertion]]", region_keys},
        {"import", "[[import]]", {"file", "format", "material", "density"}},
        {"outlet", "[[outlet]]", {"name", "region"}},
        {"outlet.region", "the region table of [[outlet]]", region_keys},
        {"mesh",
         "[[mesh]]",
         {"name", "file", "generator", "parameters", "material", "motion", "axis_point", "axis_direction",
          "angular_velocity", "rpm", "spin_up_time", "velocity", "start_time", "stress_axial_bins",
          "stress_angular_bins", "stress_axial_min", "stress_axial_max", "stress_axis_point", "stress_axis_direction"}},
        {"cg", "[[cg]]", {"name",  "grid",        "kernel", "width", "x",      "y",     "z",
                          "r",     "theta",       "zeta",   "phi",   "origin", "axis",  "reference",
                          "pitch", "follow_mesh", "start",  "end",   "every",  "fabric"}},
        {"time", "[time]", {"dt", "rayleigh_fraction", "end_time", "max_impact_speed"}},
        {"neighbour", "[neighbour]", {"skin", "sort_every"}},
        {"output",
         "[output]",
         {"snapshot_interval", "timeseries_interval", "checkpoint_interval", "log_interval", "startup_time",
          "flow_axis", "flow_planes", "snapshot_every_steps", "snapshot_times", "snapshot_fields", "snapshot_contacts"}},
    };
}

}  // namespace

const std::vector<Section>& sections() {
    static const std::vector<Section> all = make_sections();
    return all;
}

const Section& section(std::string_view id) {
    for (const auto& s : sections())
        if (s.id == id) return s;
    throw std::logic_error("scene schema has no section '" + std::string(id) + "'");
}

std::vector<std::string> sections_accepting(std::string_view key, std::string_view except) {
    std::vector<std::string> out;
    for (const auto& s : sections()) {
        if (s.id == except) continue;
        for (const auto& k : s.keys)
            if (k == key) out.push_back(s.display);
    }
    return out;
}

}  // namespace screwdem::scene::detail

namespace screwdem::scene {

std::vector<std::string> accepted_keys() {
    std::vector<std::string> out;
    for (const auto& s : detail::sections())
        for (const auto& k : s.keys) out.push_back(s.id.empty() ? k : s.id + "." + k);
    return out;
}

}  // namespace screwdem::scene
