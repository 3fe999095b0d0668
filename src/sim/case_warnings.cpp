#include "screwdem/sim/case_warnings.hpp"

#include <algorithm>
#include <cmath>
#include <iomanip>
#include <sstream>

#include "screwdem/geometry/mesh_command.hpp"
#include "screwdem/geometry/opening_pinch.hpp"
#include "screwdem/scene/size_moments.hpp"

namespace screwdem::sim {

namespace {

using Motion = scene::MeshWallSpec::Motion;

/// True if the mesh's rotation axis is the x axis through the origin, the axis the generators
/// build screw and barrel about (so the generated clearance is the clearance of the run).
bool turns_about_x_axis(const scene::MeshWallSpec& m, double length_scale) {
    const Vec3 a = normalized(m.axis_direction);
    const Vec3 off = m.axis_point - a * dot(m.axis_point, a);
    return std::fabs(std::fabs(a.x) - 1.0) < 1e-9 && norm(off) < 1e-9 * length_scale;
}

std::string mm(double metres) {
    std::ostringstream s;
    s << std::setprecision(3) << metres * 1e3 << " mm";
    return s.str();
}

}  // namespace

double largest_particle_diameter(const scene::Scene& sc, double largest_present_radius) {
    double r = largest_present_radius;
    for (const auto& ins : sc.insertions) r = std::max(r, scene::largest_radius(ins.size));
    return 2.0 * r;
}

std::vector<std::string> opening_pinch_warnings(const scene::Scene& sc, double d_max) {
    std::vector<std::string> out;
    for (const auto& s : sc.meshes) {
        if (s.generator != "screw" || s.motion != Motion::rotate || s.angular_velocity == 0.0) continue;
        const geometry::ScrewParams screw = geometry::screw_parameters(s.generator_parameters, s.where);
        if (!turns_about_x_axis(s, screw.flight_radius)) continue;
        for (const auto& b : sc.meshes) {
            if (b.generator != "barrel" || b.motion != Motion::fixed) continue;
            const geometry::BarrelParams barrel = geometry::barrel_parameters(b.generator_parameters, b.where);
            // Only openings inside the domain along the axis: particles never reach one beyond the
            // box, and along a periodic axis the open ends of a barrel are not ends (a periodic
            // screw case extends its open barrel past the box).
            auto pinches = geometry::openings_pinching(screw, barrel, d_max);
            std::erase_if(pinches, [&](const geometry::OpeningPinch& o) {
                const bool open_end = o.opening == "open start" || o.opening == "open end";
                return o.x_hi < sc.box.lo.x || o.x_lo > sc.box.hi.x || (open_end && sc.box.periodic(0));
            });
            if (pinches.empty()) continue;
            const double c = pinches.front().clearance;
            std::ostringstream w;
            w << "warning: " << s.where.str() << ": mesh '" << s.name
              << "' leaves a flight-barrel clearance c = R_b - R_f = " << mm(barrel.radius) << " - "
              << mm(screw.flight_radius) << " = " << mm(c)
              << ", less than the largest particle diameter d_max = " << mm(d_max) << ", and its flight sweeps the ";
            for (std::size_t k = 0; k < pinches.size(); ++k)
                w << (k == 0                    ? ""
                      : k + 1 == pinches.size() ? " and the "
                                                : ", the ")
                  << pinches[k].opening << " (x = " << mm(pinches[k].x_lo)
                  << (pinches[k].x_hi > pinches[k].x_lo ? " to " + mm(pinches[k].x_hi) : std::string()) << ")";
            w << " of mesh '" << b.name << "' (" << b.where.str() << ").\n"
              << "  what happens: a particle hanging out of the opening over the flight rim cannot pass under the rim "
                 "(c < d); the flight edge sweeps under it and pinches it against the rim of the opening. The screw's "
                 "motion is prescribed, so the overlap grows until the particle is squeezed back out of the opening; "
                 "under a hopper charge it is held there, and the run stops with 'runaway overlap' "
                 "(docs/stability.md, case 6).\n"
              << "  fix: a clearance c >= d_max: flight_radius <= " << mm(barrel.radius - d_max)
              << " (or a barrel radius >= " << mm(screw.flight_radius + d_max)
              << "); or end the flight before the opening; with c < d_max only a light load over the opening and a "
                 "stiffness whose overlap at that load stays small keep the run going (docs/stability.md, case 6)";
            out.push_back(w.str());
        }
    }
    return out;
}

}  // namespace screwdem::sim
