// One wall model: a sphere sliding and spinning on the box's floor and on a flat triangle mesh in
// the same plane gets the same force, torque and contact history step by step, because box faces
// and meshes evaluate the composed law through one entry point and one wall contact state
// (contact::evaluate_wall_contact, wall_contact_state: R* = R_i, m* = m_i, I_r = I_i + m_i R_i²).
// Cross-variant test (STYLE.md): only the rounding of the mesh's closest point may differ.
#include <gtest/gtest.h>

#include <cmath>

#include "screwdem/contact/wall_forces.hpp"
#include "screwdem/walls/mesh_contact_law.hpp"
#include "screwdem/walls/triangle_grid.hpp"
#include "test_meshes.hpp"

namespace screwdem::walls {
namespace {

using Law = contact::GeneralHertzLaw;  // Mindlin ξ, EPSD rolling M_k, SJKR: every history and torque

/// Glass spheres on a steel wall with friction, rolling friction and cohesion.
contact::InteractionTable glass_on_steel() {
    contact::Interaction gs;
    gs.a = "glass";
    gs.b = "steel";
    gs.friction = 0.3;
    gs.rolling_friction = 0.05;
    gs.cohesion_energy_density = 1e5;
    contact::Interaction gg = gs;
    gg.b = "glass";
    return contact::InteractionTable({{"glass", 6e10, 0.25, 2500.0, {}}, {"steel", 2e11, 0.3, 7800.0, {}}}, {gg, gs},
                                     {"glass"}, {"steel"});
}

void expect_close(const Vec3& mesh, const Vec3& box, double scale, std::uint64_t step, const char* what) {
    ASSERT_LT(norm(mesh - box), 1e-9 * scale) << what << " at step " << step << ": mesh " << mesh.x << " " << mesh.y
                                              << " " << mesh.z << ", box " << box.x << " " << box.y << " " << box.z;
}

}  // namespace

TEST(MeshContactLaw, FlatMeshAndBoxFloorAreOneWallModel) {
    const double R = 0.005, delta = 4e-5, dt = 1e-6;
    const auto table = glass_on_steel();
    contact::LawParams params;
    params.dt = dt;
    domain::Box box;
    box.lo = {-1, -1, 0};
    box.hi = {1, 1, 1};
    box.boundary = {domain::Boundary::open, domain::Boundary::open, domain::Boundary::walls};
    MeshWall wall(testing::irregular_square(0.06, 0.0, 400, 5), 1);
    TriangleGrid grid;
    grid.build(wall, 0.012);
    WallCandidates cand;
    WallContactHistory<MeshContactHistory> mesh_history;
    contact::WallHistory box_history;
    box_history.prepare<Law>(contact::box_faces);
    const std::size_t floor = 2 * 2 + 0;  // entry of the lower z face (slot 0)
    particles::ParticleStore on_mesh, on_box;
    const Vec3 v{0.8, 0.3, 0.0}, w{40.0, -120.0, 15.0};  // slides, rolls and spins
    on_mesh.add(3, {0.01, 0.01, R - delta}, v, w, R, 2500.0, 0);
    on_box = on_mesh;
    MeshContactLaw<Law> law{&on_mesh, &table, params};
    for (std::uint64_t s = 0; s < 4000; ++s) {
        // Prescribed motion: the overlap breathes so the normal force changes, the sphere crosses triangles.
        const Vec3 x = Vec3{0.01, 0.01, R - delta * (1.0 + 0.5 * std::sin(1e-3 * s))} + v * (dt * s);
        on_mesh.position[0] = on_box.position[0] = x;
        if (s % 100 == 0) cand.build(wall, grid, on_mesh.position, on_mesh.radius, 0.001);
        on_mesh.clear_forces();
        on_box.clear_forces();
        ASSERT_EQ(evaluate_wall_contacts(wall, cand, on_mesh, mesh_history, law, s).contacts, 1u);
        ASSERT_EQ(contact::compute_box_wall_forces<Law>(on_box, box, 1, box_history, table, params).contacts, 1u);
        const double f = norm(on_box.force[0]);
        expect_close(on_mesh.force[0], on_box.force[0], f, s, "force");
        expect_close(on_mesh.torque[0], on_box.torque[0], f * R, s, "torque");
        const auto e = mesh_history.entries(3);
        ASSERT_EQ(e.size(), 1u);
        expect_close(e[0].value.tangential, box_history.tangential[floor], R * 1e-3, s, "tangential history");
        expect_close(e[0].value.rolling, box_history.rolling[floor], f * R * 1e-3, s, "rolling history");
    }
    EXPECT_GT(norm(box_history.tangential[floor]), 0.0);
    EXPECT_GT(norm(box_history.rolling[floor]), 0.0);
}

}  // namespace screwdem::walls
