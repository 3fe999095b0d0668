// Openings of a barrel that a flight sweeps with a clearance below a particle diameter
// (geometry/opening_pinch.hpp).
#include <gtest/gtest.h>

#include "screwdem/geometry/opening_pinch.hpp"

using namespace screwdem;
using namespace screwdem::geometry;

namespace {

/// The feeder_demo geometry: flight x = 3.5..49.1 mm (faces included: 2.75..49.85 mm), barrel
/// R_b = 12 mm, L = 60 mm, inlet circle of radius 8 mm at x = 15 mm, bottom slot over 40..60 mm.
ScrewParams feeder_screw(double flight_radius) {
    ScrewParams s;
    s.x0 = 0.001;
    s.shaft_length = 0.058;
    s.shaft_radius = 0.0035;
    s.flight_radius = flight_radius;
    s.pitch = 0.024;
    s.flight_thickness = 0.0015;
    s.turns = 1.9;
    s.flight_start = 0.0025;
    return s;
}

BarrelParams feeder_barrel() {
    BarrelParams b;
    b.radius = 0.012;
    b.length = 0.06;
    b.slot = SlotSide::bottom;
    b.slot_length = 0.02;
    b.inlet.shape = HopperShape::conical;
    b.inlet.x_center = 0.015;
    b.inlet.bottom_radius = 0.008;
    return b;
}

}  // namespace

TEST(OpeningPinch, FlightExtentIsTheHelixEndsPlusHalfTheThickness) {
    const auto [lo, hi] = flight_axial_extent(feeder_screw(0.0115));
    EXPECT_NEAR(lo, 0.001 + 0.0025 - 0.00075, 1e-15);
    EXPECT_NEAR(hi, 0.001 + 0.0025 + 1.9 * 0.024 + 0.00075, 1e-15);  // constant pitch: N p
}

TEST(OpeningPinch, SmallClearanceUnderInletAndOverSlotIsFound) {
    const auto p = openings_pinching(feeder_screw(0.0115), feeder_barrel(), 0.0022);
    ASSERT_EQ(p.size(), 2u);
    EXPECT_EQ(p[0].opening, "exit slot");
    EXPECT_NEAR(p[0].x_lo, 0.04, 1e-15);
    EXPECT_NEAR(p[0].x_hi, 0.06, 1e-15);
    EXPECT_EQ(p[1].opening, "inlet");
    EXPECT_NEAR(p[1].x_lo, 0.007, 1e-15);
    EXPECT_NEAR(p[1].x_hi, 0.023, 1e-15);
    EXPECT_NEAR(p[0].clearance, 0.0005, 1e-15);
}

TEST(OpeningPinch, ClearanceOfAtLeastTheDiameterIsSafe) {
    EXPECT_TRUE(openings_pinching(feeder_screw(0.0096), feeder_barrel(), 0.0022).empty());  // c = 2.4 mm
    EXPECT_TRUE(openings_pinching(feeder_screw(0.0098), feeder_barrel(), 0.0022).empty());  // c = d_max
    EXPECT_EQ(openings_pinching(feeder_screw(0.00981), feeder_barrel(), 0.0022).size(), 2u);
}

TEST(OpeningPinch, ClosedBarrelOrOpeningsOutOfReachAreSafe) {
    BarrelParams closed = feeder_barrel();
    closed.slot = SlotSide::none;
    closed.inlet.shape = HopperShape::none;
    EXPECT_TRUE(openings_pinching(feeder_screw(0.0115), closed, 0.0022).empty());
    // A flight ending at 30.5 mm (1 turn): the slot starts 9.5 mm further on, out of reach of a
    // particle (d_max/2 = 1.1 mm); the inlet is still swept.
    ScrewParams short_flight = feeder_screw(0.0115);
    short_flight.turns = 1.0;
    const auto p = openings_pinching(short_flight, feeder_barrel(), 0.0022);
    ASSERT_EQ(p.size(), 1u);
    EXPECT_EQ(p[0].opening, "inlet");
    // Open ends count as openings where the flight reaches them.
    BarrelParams open_end = closed;
    open_end.closed_end = false;
    open_end.length = 0.05;  // end at 50 mm, flight face at 49.85 mm
    const auto q = openings_pinching(feeder_screw(0.0115), open_end, 0.0022);
    ASSERT_EQ(q.size(), 1u);
    EXPECT_EQ(q[0].opening, "open end");
}
