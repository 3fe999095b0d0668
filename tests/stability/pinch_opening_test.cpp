// Stability case 6: beads pinched between the flight edge and the rim of a barrel opening
// (cases/stability/pinch_opening.toml: hopper inlet and bottom exit slot, clearance c = 0.5 d),
// and the `screwdem check` warning for that geometry.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <sstream>

#include "screwdem/geometry/mesh_command.hpp"
#include "screwdem/geometry/screw.hpp"
#include "screwdem/sim/run.hpp"
#include "screwdem/sim/simulation.hpp"
#include "stability_support.hpp"

using namespace screwdem;
using namespace screwdem::stability_test;

namespace {

const scene::MeshWallSpec& mesh_spec(const scene::Scene& sc, const std::string& name) {
    for (const auto& m : sc.meshes)
        if (m.name == name) return m;
    throw std::runtime_error("no mesh " + name);
}

std::string check_output(const std::vector<std::string>& overrides) {
    const auto sc = load_stability_case("pinch_opening.toml", overrides);
    std::ostringstream out;
    sim::check_case(sc, out);
    return out.str();
}

}  // namespace

TEST(StabilityPinchOpening, CheckWarnsOnlyForSmallClearanceAtAnOpening) {
    // The case: c = 1 mm < d = 2 mm under the inlet and over the slot.
    const std::string warned = check_output({});
    EXPECT_NE(warned.find("warning:"), std::string::npos) << warned;
    EXPECT_NE(warned.find("c = R_b - R_f = 12 mm - 11 mm = 1 mm"), std::string::npos) << warned;
    EXPECT_NE(warned.find("d_max = 2 mm"), std::string::npos) << warned;
    EXPECT_NE(warned.find("inlet"), std::string::npos) << warned;
    EXPECT_NE(warned.find("exit slot"), std::string::npos) << warned;
    EXPECT_NE(warned.find("pinches it against the rim"), std::string::npos) << warned;
    EXPECT_NE(warned.find("fix: a clearance c >= d_max: flight_radius <= 10 mm"), std::string::npos) << warned;
    // A clearance larger than the diameter: the bead passes under the rim.
    const std::string wide = check_output({"mesh.0.parameters.flight_radius=0.0099"});
    EXPECT_EQ(wide.find("warning:"), std::string::npos) << wide;
    // The same small clearance in a barrel without openings (the hopper then only stands on it).
    const std::string closed = check_output({"mesh.1.parameters.slot=none", "mesh.1.parameters.inlet=none"});
    EXPECT_EQ(closed.find("warning:"), std::string::npos) << closed;
    // Only the slot left open: still warned, naming the slot alone.
    const std::string slot = check_output({"mesh.1.parameters.inlet=none"});
    EXPECT_NE(slot.find("exit slot"), std::string::npos) << slot;
    EXPECT_EQ(slot.find("inlet"), std::string::npos) << slot;
    // The periodic screw case: c = 0.5 mm < d with an open barrel whose ends lie beyond the
    // periodic box; no particle reaches them.
    std::ostringstream periodic;
    sim::check_case(scene::load_case(std::string(SCREWDEM_SOURCE_DIR) + "/cases/screw_periodic_frictional.toml"),
                    periodic);
    EXPECT_EQ(periodic.str().find("warning:"), std::string::npos) << periodic.str();
}

TEST(StabilityPinchOpening, BeadsPinchedAtTheInletKeepOverlapBelowATenthOfTheRadius) {
    // The first 0.3 s (0.6 revolution) of the case: the charge lands on the screw and the flight
    // sweeps under the beads hanging in the inlet (the whole 5-revolution case: docs/stability.md).
    const auto sc = load_stability_case("pinch_opening.toml", {"time.end_time=0.3"});
    sim::Simulation sim(sc, 1);
    const auto screw = geometry::screw_parameters(mesh_spec(sc, "screw").generator_parameters, {});
    const double R_b = 0.012;
    std::size_t screw_index = 0;
    for (std::size_t k = 0; k < sim.mesh_count(); ++k)
        if (sim.mesh_name(k) == "screw") screw_index = k;
    const std::uint64_t steps = static_cast<std::uint64_t>(sc.time.end_time / sim.dt() + 0.5);
    double max_overlap = 0.0, max_pinch_overlap = 0.0;
    std::uint64_t pinch_steps = 0;
    for (std::uint64_t k = 0; k < steps; ++k) {
        sim.step();
        max_overlap = std::max(max_overlap, sim.diagnostics().max_overlap_ratio);
        if (k % 10 != 0) continue;
        // A bead pinched at an opening: it reaches out past the barrel radius (it hangs in the
        // inlet or the slot) and touches the exact flight (body frame of the screw).
        const auto& p = sim.particles();
        const double a = sim.mesh_angle(screw_index) * (sim.mesh_axis(screw_index).x < 0 ? -1.0 : 1.0);
        bool pinched = false;
        for (std::size_t i = 0; i < p.size(); ++i) {
            const Vec3 x = p.position[i];
            const double rho = std::hypot(x.y, x.z);
            if (rho + p.radius[i] <= R_b || rho - p.radius[i] >= screw.flight_radius) continue;
            const double d = geometry::screw_signed_distance(screw, to_body_x(x, a));
            if (d < p.radius[i]) {
                pinched = true;
                max_pinch_overlap = std::max(max_pinch_overlap, 1.0 - d / p.radius[i]);
            }
        }
        pinch_steps += pinched;
    }
    std::printf(
        "[pinch_opening] steps %llu, max overlap/R %.4f, sampled steps with a bead hanging out of an opening "
        "on the flight %llu, their max flight overlap/R %.4f, lost %zu\n",
        static_cast<unsigned long long>(steps), max_overlap, static_cast<unsigned long long>(pinch_steps),
        max_pinch_overlap, static_cast<std::size_t>(sim.remover().lost_count()));
    EXPECT_GT(pinch_steps, 10u) << "the case must really put beads between the flight edge and an opening";
    EXPECT_LT(max_overlap, 0.1);
    EXPECT_EQ(sim.remover().lost_count(), 0u) << "no bead may leave the barrel but through the slot";
}
