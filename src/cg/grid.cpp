#include "screwdem/cg/grid.hpp"

#include <cmath>

#include "screwdem/core/constants.hpp"

namespace screwdem::cg {

namespace {

void fail(const std::string& key, const std::string& what, const std::string& fix) {
    detail::throw_input_error("cg.grid." + key, what, fix);
}

}  // namespace

GridSpec GridSpec::cartesian(const Vec3& lo, const Vec3& hi, std::array<std::size_t, 3> cells,
                             std::array<bool, 3> averaged) {
    GridSpec s;
    s.system = CoordinateSystem::cartesian;
    for (int a = 0; a < 3; ++a) s.axes[a] = {lo[a], hi[a], averaged[a] ? 1 : cells[a], averaged[a]};
    return s;
}

GridSpec GridSpec::cylindrical(const Vec3& origin, const Vec3& axis, const Vec3& reference, GridAxis r, GridAxis theta,
                               GridAxis z) {
    GridSpec s;
    s.system = CoordinateSystem::cylindrical;
    s.origin = origin;
    s.axis = axis;
    s.reference = reference;
    s.axes = {r, theta, z};
    return s;
}

GridSpec GridSpec::helical(const Vec3& origin, const Vec3& axis, const Vec3& reference, double pitch, GridAxis r,
                           GridAxis zeta, GridAxis phi) {
    GridSpec s = cylindrical(origin, axis, reference, r, zeta, phi);
    s.system = CoordinateSystem::helical;
    s.pitch = pitch;
    return s;
}

const char* coordinate_system_name(CoordinateSystem system) {
    switch (system) {
        case CoordinateSystem::cartesian: return "cartesian";
        case CoordinateSystem::cylindrical: return "cylindrical";
        case CoordinateSystem::helical: return "helical";
    }
    return "?";
}

Grid::Grid(const GridSpec& spec) : spec_(spec) {
    const auto names = axis_names();
    for (int a = 0; a < 3; ++a) {
        GridAxis& ax = spec_.axes[a];
        if (!(ax.hi > ax.lo) || !std::isfinite(ax.lo) || !std::isfinite(ax.hi))
            fail(names[a], "axis range must satisfy lo < hi", "give finite bounds with lo < hi");
        if (ax.averaged) ax.cells = 1;
        if (ax.cells == 0) fail(names[a], "axis needs at least one cell", "set cells >= 1");
        if (is_radial(a) && ax.lo < 0.0)
            fail(names[a], "the radius cannot be negative", "set the lower radius bound >= 0");
        if (is_angular(a) && ax.hi - ax.lo > 2.0 * pi * (1.0 + 1e-12))
            fail(names[a], "an angular range cannot exceed 2π", "use a range within [0, 2π]");
        width_[a] = (ax.hi - ax.lo) / double(ax.cells);
        measure_[a].resize(ax.cells);
        for (std::size_t j = 0; j < ax.cells; ++j) {
            const double lo = edge(a, j), hi = edge(a, j + 1);
            measure_[a][j] = is_radial(a) ? 0.5 * (hi * hi - lo * lo) : hi - lo;
        }
    }
    if (spec_.system == CoordinateSystem::cartesian) return;
    if (norm(spec_.axis) == 0.0) fail("axis", "the symmetry axis is the zero vector", "give a direction");
    spec_.axis = normalized(spec_.axis);
    const Vec3 ref = spec_.reference - dot(spec_.reference, spec_.axis) * spec_.axis;
    if (norm(ref) < 1e-9 * norm(spec_.reference) || norm(spec_.reference) == 0.0)
        fail("reference", "the reference direction is parallel to the axis",
             "give a direction normal to the axis for θ = 0");
    e1_ = normalized(ref);
    e2_ = cross(spec_.axis, e1_);
    spec_.reference = e1_;
    if (spec_.system == CoordinateSystem::helical && !(std::abs(spec_.pitch) > 0.0))
        fail("pitch", "a helical grid needs a non-zero pitch", "set pitch [m] (negative: left-handed)");
}

bool Grid::is_angular(int a) const {
    return (spec_.system == CoordinateSystem::cylindrical && a == 1) ||
           (spec_.system == CoordinateSystem::helical && a == 2);
}

bool Grid::is_radial(int a) const { return spec_.system != CoordinateSystem::cartesian && a == 0; }

bool Grid::is_axial(int a) const {
    return (spec_.system == CoordinateSystem::cylindrical && a == 2) ||
           (spec_.system == CoordinateSystem::helical && a == 1);
}

LocalPoint Grid::locate(const Vec3& x) const {
    LocalPoint p;
    if (spec_.system == CoordinateSystem::cartesian) {
        p.q = {x.x, x.y, x.z};
        p.frame = {Vec3{1, 0, 0}, Vec3{0, 1, 0}, Vec3{0, 0, 1}};
        return p;
    }
    const Vec3 d = x - spec_.origin;
    const double z = dot(d, spec_.axis);
    const Vec3 rho = d - z * spec_.axis;
    const double r = norm(rho);
    const double theta = std::atan2(dot(rho, e2_), dot(rho, e1_));
    // On the axis the radial direction is undefined; any normal direction gives the same fields
    // there because r = 0 contributes no θ-momentum, so take θ = 0.
    const Vec3 er = r > 0.0 ? rho / r : e1_;
    const Vec3 et = cross(spec_.axis, er);
    if (spec_.system == CoordinateSystem::cylindrical) {
        p.q = {r, theta, z};
        p.frame = {er, et, spec_.axis};
        return p;
    }
    const double h = spec_.pitch / (2.0 * pi);
    const double s = 1.0 / std::sqrt(r * r + h * h);
    p.q = {r, z, theta - z / h - spec_.phase};
    p.frame = {er, (r * spec_.axis - h * et) * s, (r * et + h * spec_.axis) * s};
    return p;
}

Vec3 Grid::to_cartesian(const std::array<double, 3>& q) const {
    if (spec_.system == CoordinateSystem::cartesian) return {q[0], q[1], q[2]};
    double theta = q[1], z = q[2];
    if (spec_.system == CoordinateSystem::helical) {
        z = q[1];
        theta = q[2] + z * 2.0 * pi / spec_.pitch + spec_.phase;
    }
    return spec_.origin + z * spec_.axis + q[0] * (std::cos(theta) * e1_ + std::sin(theta) * e2_);
}

std::array<std::string, 3> Grid::axis_names() const {
    switch (spec_.system) {
        case CoordinateSystem::cartesian: return {"x", "y", "z"};
        case CoordinateSystem::cylindrical: return {"r", "theta", "z"};
        case CoordinateSystem::helical: return {"r", "zeta", "phi"};
    }
    return {"?", "?", "?"};
}

std::array<std::string, 3> Grid::axis_units() const {
    switch (spec_.system) {
        case CoordinateSystem::cartesian: return {"m", "m", "m"};
        case CoordinateSystem::cylindrical: return {"m", "rad", "m"};
        case CoordinateSystem::helical: return {"m", "m", "rad"};
    }
    return {"?", "?", "?"};
}

}  // namespace screwdem::cg
