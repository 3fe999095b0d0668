// Degenerate triangles are judged one by one (area against the triangle's own longest edge²):
// a floor next to one far, huge stray triangle keeps its triangles (relative to the largest
// triangle it was dropped whole, and every bead fell through), while a true sliver is dropped
// and counted.
#include <gtest/gtest.h>

#include "screwdem/walls/mesh_wall.hpp"

using namespace screwdem;

TEST(DegenerateTriangles, AFarStrayTriangleDoesNotDropTheFloor) {
    TriangleMesh m;
    m.name = "floor";
    // Floor: a 1 cm square (twice-area 1e-4 m^2 per triangle); stray: a 1000 km triangle
    // (twice-area 1e12 m^2). The floor is 1e-16 of the largest, below the old cut of 1e-14.
    m.vertices = {{0, 0, 0},     {0.01, 0, 0},  {0.01, 0.01, 0}, {0, 0.01, 0},
                  {1e6, 0, 1e3}, {2e6, 0, 1e3}, {1e6, 1e6, 1e3}};
    m.triangles = {{0, 1, 2}, {0, 2, 3}, {4, 5, 6}};
    const walls::MeshWall w(m, 0);
    EXPECT_EQ(w.dropped_triangles(), 0u);
    EXPECT_EQ(w.triangle_count(), 3u);
}

TEST(DegenerateTriangles, ASliverIsDroppedAndCounted) {
    TriangleMesh m;
    m.name = "sliver";
    // Triangle 1 is collinear up to 1e-14 m over 1 m: area 5e-15 m^2, below 1e-12 x (1 m)^2.
    m.vertices = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}, {0.5, 1e-14, 0}};
    m.triangles = {{0, 1, 2}, {0, 1, 3}};
    const walls::MeshWall w(m, 0);
    EXPECT_EQ(w.dropped_triangles(), 1u);
    EXPECT_EQ(w.triangle_count(), 1u);
}
