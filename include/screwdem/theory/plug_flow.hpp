#pragma once
/// \file
/// Plug flow in a completely filled screw feeder with a frictionless screw and shaft and a
/// frictional barrel, no gravity (Nott, "Precision powder feeding", seed slide "Simple macroscopic
/// balance to determine feed rate"; derivation in docs/theory.md):
///   v_z = omega R_b pi x / (pi^2 + x^2),  Omega_plug = omega x^2 / (pi^2 + x^2),  x = p / (2 R_b),
/// i.e. the plug moves, in the lab frame, along the normal of the flight helix at the barrel. The
/// axial speed is largest at x = pi (helix angle 45 degrees at the barrel). The volumetric feed
/// rate is v_z times the open cross-section of the annulus R_s < r < R_b minus the flights, whose
/// thickness e is measured normal to the flight surface (thin-flight approximation, error O(e^2)).

namespace screwdem::theory {

/// Screw and barrel geometry; the helix is right-handed with lead `pitch` per revolution.
struct ScrewGeometry {
    double barrel_radius = 0.02;      ///< R_b [m]
    double shaft_radius = 0.006;      ///< R_s [m]
    double pitch = 0.04;              ///< p: axial advance of one flight per revolution (lead) [m]
    double flight_thickness = 0.002;  ///< e, measured normal to the flight surface [m]
    int starts = 1;                   ///< number of flights (starts) within one lead [-]
};

/// Inputs of plug_flow.
struct PlugFlowParams {
    ScrewGeometry screw;               ///< geometry
    double omega = 6.283185307179586;  ///< screw angular speed [rad/s] (60 rpm)
    double phi = 0.6;                  ///< bulk solids volume fraction of the plug [-]
    double rho_p = 2500.0;             ///< particle (solid) density [kg/m^3]
};

/// Plug-flow kinematics and feed rates.
struct PlugFlowResult {
    double x = 0.0;                      ///< p / (2 R_b) [-]
    double helix_angle = 0.0;            ///< flight helix angle at the barrel, atan(p/(2 pi R_b)) [rad]
    double axial_velocity = 0.0;         ///< v_z [m/s]
    double plug_angular_velocity = 0.0;  ///< Omega_plug, same sense as omega [rad/s]
    double open_area = 0.0;              ///< cross-section open to the plug in a plane z = const [m^2]
    double volumetric_feed_rate = 0.0;   ///< Q = v_z * open_area [m^3/s]
    double mass_feed_rate = 0.0;         ///< rho_p phi Q [kg/s]
};

/// v_z / (omega R_b) = pi x / (pi^2 + x^2) [-].
double plug_axial_velocity_ratio(double x);
/// Omega_plug / omega = x^2 / (pi^2 + x^2) [-].
double plug_angular_velocity_ratio(double x);
/// Open cross-section [m^2]: pi (R_b^2 - R_s^2) - (2 pi n e / p) int_{R_s}^{R_b} sqrt(r^2 + c^2) dr,
/// c = p / (2 pi): the flight at radius r blocks an axial width e sqrt(r^2 + c^2)/r per start.
double open_area(const ScrewGeometry& screw);
/// Full plug-flow result; throws std::invalid_argument for impossible geometry.
PlugFlowResult plug_flow(const PlugFlowParams& params);
/// Value of x that maximises v_z at fixed omega and R_b: exactly pi.
double optimum_x_axial_velocity();
/// Value of x that maximises the volumetric feed rate once the flights' blockage (which grows as p
/// shrinks) is included; golden-section search on x in [0.05, 20] [-].
double optimum_x_feed_rate(const PlugFlowParams& params);

}  // namespace screwdem::theory
