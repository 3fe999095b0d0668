#include "screwdem/contact/interaction_table.hpp"

#include <algorithm>
#include <cmath>

#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"

namespace screwdem::contact {

double damping_ratio_from_restitution(double e) {
    const double l = std::log(e);
    return l / std::sqrt(l * l + pi * pi);
}

void PairCoefficients::derive() {
    // LIGGGHTS 3.8 normal_model_hertz.h / tangential_model_history.h: γ = -2 sqrt(5/6) β sqrt(S m*)
    // with S_n = 2 Y* sqrt(R* δ) and S_t = 8 G* sqrt(R* δ).
    const double tsuji = -2.0 * std::sqrt(5.0 / 6.0) * beta;
    hertz_normal_damping = tsuji * std::sqrt(2.0 * youngs_eff);
    hertz_tangential_damping = tsuji * std::sqrt(8.0 * shear_eff);
    linear_tangential_damping_ratio = std::sqrt(tangential_stiffness_ratio);
}

namespace {

std::string join_names(const std::vector<Material>& m) {
    std::string s;
    for (const auto& x : m) s += (s.empty() ? "'" : ", '") + x.name + "'";
    return s;
}

}  // namespace

InteractionTable::InteractionTable(const std::vector<Material>& materials, const std::vector<Interaction>& interactions,
                                   const std::vector<std::string>& particle_materials,
                                   const std::vector<std::string>& wall_materials, const std::string& source_file)
    : n_(static_cast<std::uint32_t>(materials.size())),
      table_(materials.size() * materials.size()),
      materials_(materials) {
    for (const auto& in : interactions) {
        const std::uint32_t a = index_of(in.a, in.where);
        const std::uint32_t b = index_of(in.b, in.where);
        PairCoefficients& c = table_[a * n_ + b];
        if (c.defined)
            throw InputError(in.where, "interactions", "the pair ('" + in.a + "', '" + in.b + "') is defined twice",
                             "keep one [[interactions]] block per material pair (order of a, b is irrelevant)");
        const auto& ma = materials[a];
        const auto& mb = materials[b];
        // Johnson 1985, eq. 4.22; an infinite E (rigid wall) contributes zero compliance.
        c.youngs_eff = 1.0 / ((1.0 - ma.poisson_ratio * ma.poisson_ratio) / ma.youngs_modulus +
                              (1.0 - mb.poisson_ratio * mb.poisson_ratio) / mb.youngs_modulus);
        // Mindlin 1949 as written in LIGGGHTS 3.8 (tangential_model_history.h).
        c.shear_eff = 1.0 / (2.0 * (2.0 - ma.poisson_ratio) * (1.0 + ma.poisson_ratio) / ma.youngs_modulus +
                             2.0 * (2.0 - mb.poisson_ratio) * (1.0 + mb.poisson_ratio) / mb.youngs_modulus);
        c.restitution = in.restitution;
        c.beta = damping_ratio_from_restitution(in.restitution);
        c.friction = in.friction;
        c.rolling_friction = in.rolling_friction;
        c.rolling_damping = in.rolling_damping;
        c.cohesion_energy_density = in.cohesion_energy_density;
        c.surface_energy = in.surface_energy;
        c.normal_stiffness = in.normal_stiffness;
        c.tangential_stiffness_ratio = in.tangential_stiffness_ratio;
        c.defined = true;
        c.derive();
        table_[b * n_ + a] = c;
    }
    // Pairs that can meet: (particle, particle) and (particle, wall).
    std::vector<char> is_particle(n_, 0), is_wall(n_, 0);
    for (const auto& name : particle_materials) is_particle[index_of(name, SourceLocation{source_file})] = 1;
    for (const auto& name : wall_materials) is_wall[index_of(name, SourceLocation{source_file})] = 1;
    const bool all = particle_materials.empty() && wall_materials.empty();
    for (std::uint32_t a = 0; a < n_; ++a)
        for (std::uint32_t b = a; b < n_; ++b) {
            const bool meet = all || (is_particle[a] && (is_particle[b] || is_wall[b])) || (is_particle[b] && is_wall[a]);
            if (!meet || table_[a * n_ + b].defined) continue;
            SourceLocation where = materials[b].where;
            if (where.file.empty()) where.file = source_file;
            throw InputError(where, "interactions",
                             "no [[interactions]] block for the material pair ('" + materials[a].name + "', '" +
                                 materials[b].name + "'), which can come into contact",
                             "add\n    [[interactions]]\n    a = \"" + materials[a].name + "\"\n    b = \"" +
                                 materials[b].name + "\"\n    restitution = 0.5\n    friction = 0.5");
        }
}

std::uint32_t InteractionTable::index_of(const std::string& name, const SourceLocation& where) const {
    for (std::uint32_t k = 0; k < n_; ++k)
        if (materials_[k].name == name) return k;
    throw InputError(where, "material", "unknown material '" + name + "'",
                     "use one of the [[materials]] names: " + join_names(materials_));
}

namespace {
template <class F>
double max_over(const std::vector<PairCoefficients>& t, F f) {
    double m = 0.0;
    for (const auto& c : t)
        if (c.defined) m = std::max(m, f(c));
    return m;
}
}  // namespace

double InteractionTable::max_friction() const {
    return max_over(table_, [](const PairCoefficients& c) { return c.friction; });
}
double InteractionTable::max_rolling_friction() const {
    return max_over(table_, [](const PairCoefficients& c) { return c.rolling_friction; });
}
double InteractionTable::max_cohesion_energy_density() const {
    return max_over(table_, [](const PairCoefficients& c) { return c.cohesion_energy_density; });
}
double InteractionTable::max_surface_energy() const {
    return max_over(table_, [](const PairCoefficients& c) { return c.surface_energy; });
}

double rayleigh_time(const Material& m, double radius) {
    const double G = m.youngs_modulus / (2.0 * (1.0 + m.poisson_ratio));
    return pi * radius * std::sqrt(m.density / G) / (0.1631 * m.poisson_ratio + 0.8766);
}

double hertz_contact_time(double effective_mass, double effective_radius, double youngs_eff, double impact_speed) {
    return 2.868266 *
           std::pow(effective_mass * effective_mass / (effective_radius * youngs_eff * youngs_eff * impact_speed), 0.2);
}

double linear_contact_time(double effective_mass, double normal_stiffness, double restitution) {
    const double l = std::log(restitution);
    return std::sqrt(effective_mass / normal_stiffness) * std::sqrt(l * l + pi * pi);
}

double hertz_max_overlap(double effective_mass, double effective_radius, double youngs_eff, double impact_speed) {
    return std::pow(15.0 * effective_mass * impact_speed * impact_speed /
                        (16.0 * youngs_eff * std::sqrt(effective_radius)),
                    0.4);
}

}  // namespace screwdem::contact
