// Derived coefficients and time scales against the values LIGGGHTS 3.8 printed for the reference
// cases (shared/reference/liggghts/README.md, "Physics common to both cases"), the effects a
// scene has, and the dispatch of the contact-law type.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <string>
#include <type_traits>

#include "screwdem/contact/effects.hpp"
#include "screwdem/contact/interaction_table.hpp"

using namespace screwdem;
using namespace screwdem::contact;

namespace {

contact::Material material(const std::string& name, double E, double nu, double rho) {
    contact::Material m;
    m.name = name;
    m.youngs_modulus = E;
    m.poisson_ratio = nu;
    m.density = rho;
    m.where = SourceLocation{"case.toml", 3, 1};
    return m;
}

contact::Interaction interaction(const std::string& a, const std::string& b, double e, double mu) {
    contact::Interaction i;
    i.a = a;
    i.b = b;
    i.restitution = e;
    i.friction = mu;
    i.where = SourceLocation{"case.toml", 12, 1};
    return i;
}

}  // namespace

TEST(InteractionTable, LiggghtsReferenceMaterial) {
    // E = 5e6 Pa, ν = 0.3, e = 0.5: LIGGGHTS gives Y* = 2.747253e6, G* = 5.656109e5, β = -0.2154538.
    InteractionTable t({material("glass", 5e6, 0.3, 2500)}, {interaction("glass", "glass", 0.5, 0.5)});
    const PairCoefficients& c = t.pair(0, 0);
    EXPECT_NEAR(c.youngs_eff, 2.747253e6, 1.0);
    EXPECT_NEAR(c.shear_eff, 5.656109e5, 0.1);
    EXPECT_NEAR(c.beta, -0.2154538, 1e-7);
    EXPECT_DOUBLE_EQ(c.friction, 0.5);
    // Rayleigh time of R = 2 mm: 2.4477e-4 s.
    EXPECT_NEAR(rayleigh_time(t.materials()[0], 0.002), 2.4477e-4, 1e-8);
    // Hertz time at 1 m/s: 5.38e-4 s pair (R* = 1 mm, m* = m/2), 6.19e-4 s wall (R* = 2 mm, m* = m).
    const double m = 8.377580e-5;
    EXPECT_NEAR(hertz_contact_time(m / 2, 0.001, c.youngs_eff, 1.0), 5.38e-4, 0.01e-4);
    EXPECT_NEAR(hertz_contact_time(m, 0.002, c.youngs_eff, 1.0), 6.19e-4, 0.01e-4);
}

TEST(InteractionTable, SymmetricMixedPairAndRigidWall) {
    const double inf = std::numeric_limits<double>::infinity();
    InteractionTable t({material("a", 7e10, 0.3, 2699), material("rigid", inf, 0.3, 1.0)},
                       {interaction("a", "a", 1.0, 0.0), interaction("rigid", "a", 0.8, 0.2)}, {"a"}, {"rigid"});
    EXPECT_EQ(t.pair(0, 1).friction, t.pair(1, 0).friction);
    EXPECT_DOUBLE_EQ(t.pair(0, 1).youngs_eff, 7e10 / (1 - 0.09));  // rigid wall: Y* = E/(1-ν²)
    EXPECT_DOUBLE_EQ(t.pair(0, 0).youngs_eff, 7e10 / (2 * (1 - 0.09)));
    EXPECT_DOUBLE_EQ(t.pair(0, 0).beta, 0.0);  // e = 1 -> no damping
    EXPECT_FALSE(t.pair(1, 1).defined);        // wall-wall pairs never meet and are not required
}

TEST(InteractionTable, MissingPairNamesFileLineAndFix) {
    try {
        InteractionTable t({material("a", 1e7, 0.3, 2500), material("b", 1e7, 0.3, 2500)},
                           {interaction("a", "a", 0.5, 0.5)}, {"a"}, {"b"}, "case.toml");
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string w = e.what();
        EXPECT_NE(w.find("case.toml:3"), std::string::npos) << w;
        EXPECT_NE(w.find("('a', 'b')"), std::string::npos) << w;
        EXPECT_NE(w.find("[[interactions]]"), std::string::npos) << w;
    }
    // Unknown material in an interaction names the interaction's line and lists the materials.
    try {
        InteractionTable t({material("a", 1e7, 0.3, 2500)}, {interaction("a", "glas", 0.5, 0.5)});
        FAIL() << "expected InputError";
    } catch (const InputError& e) {
        const std::string w = e.what();
        EXPECT_NE(w.find("case.toml:12"), std::string::npos) << w;
        EXPECT_NE(w.find("'glas'"), std::string::npos) << w;
    }
    // Duplicated pair (b, a) after (a, b).
    EXPECT_THROW(InteractionTable({material("a", 1e7, 0.3, 2500), material("b", 1e7, 0.3, 2500)},
                                  {interaction("a", "b", 0.5, 0.5), interaction("b", "a", 0.5, 0.5),
                                   interaction("a", "a", 0.5, 0.5), interaction("b", "b", 0.5, 0.5)}),
                 InputError);
    // Pairs among unused materials are not required.
    EXPECT_NO_THROW(InteractionTable({material("a", 1e7, 0.3, 2500), material("b", 1e7, 0.3, 2500)},
                                     {interaction("a", "a", 0.5, 0.5)}, {"a"}, {}));
}

TEST(InteractionTable, TimeScalesOfTheLinearLaw) {
    // t_c = π / ω_d with ω_d = ω_0 sqrt(1 - β²): e = 1 gives π sqrt(m/k).
    EXPECT_NEAR(linear_contact_time(2.0, 8.0, 1.0), 3.14159265358979 * 0.5, 1e-12);
    const double e = 0.3, b = damping_ratio_from_restitution(e);
    EXPECT_NEAR(linear_contact_time(2.0, 8.0, e), 3.14159265358979 / (2.0 * std::sqrt(1 - b * b)), 1e-12);
}

TEST(Effects, SceneDecidesTheEffects) {
    contact::LawChoice spec;
    spec.rolling = contact::RollingModel::elastic_plastic_spring_dashpot;
    spec.cohesion = contact::CohesionModel::simplified_jkr;
    auto frictionless = interaction("a", "a", 0.5, 0.0);
    frictionless.rolling_friction = 0.1;  // rolling chosen and present
    InteractionTable t({material("a", 1e7, 0.3, 2500)}, {frictionless});
    Effects e = effects_of(spec, t, Vec3{0, 0, 0});
    EXPECT_FALSE(e.friction);
    EXPECT_TRUE(e.rolling);
    EXPECT_FALSE(e.cohesion);  // sjkr chosen but k_c = 0 everywhere
    EXPECT_TRUE(e.rotation);   // rolling needs rotation
    EXPECT_FALSE(e.gravity);
    EXPECT_EQ(e.describe(), "friction off, rolling on, cohesion off, rotation on, gravity off");

    bool called = false;
    dispatch_contact_law(spec, e, [&](auto law) {
        using L = decltype(law);
        EXPECT_TRUE((std::is_same_v<L, ContactLaw<HertzTsuji, Frictionless, ElasticPlasticSpringDashpot, NoCohesion>>))
            << L::describe();
        called = true;
    });
    EXPECT_TRUE(called);

    // All off: the frictionless Hertz law has no history and no torque.
    spec.rolling = contact::RollingModel::none;
    InteractionTable plain({material("a", 1e7, 0.3, 2500)}, {interaction("a", "a", 0.5, 0.0)});
    Effects none = effects_of(spec, plain, Vec3{0, 0, -9.81});
    EXPECT_FALSE(none.rotation);
    EXPECT_TRUE(none.gravity);
    dispatch_contact_law(spec, none, [&](auto law) {
        using L = decltype(law);
        EXPECT_FALSE(L::needs_tangential_history);
        EXPECT_FALSE(L::needs_rolling_history);
        EXPECT_FALSE(L::exerts_torque);
    });

    // Linear + JKR is refused with the [contact] location.
    spec.normal = contact::NormalModel::linear;
    spec.cohesion = contact::CohesionModel::jkr;
    spec.where = SourceLocation{"case.toml", 20, 1};
    auto sticky = interaction("a", "a", 0.5, 0.3);
    sticky.surface_energy = 0.1;
    InteractionTable st({material("a", 1e7, 0.3, 2500)}, {sticky});
    Effects es = effects_of(spec, st, Vec3{});
    EXPECT_TRUE(es.cohesion);
    EXPECT_THROW(dispatch_contact_law(spec, es, [](auto) {}), InputError);
}
