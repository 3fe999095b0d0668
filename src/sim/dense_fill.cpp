#include "screwdem/sim/dense_fill.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <memory>
#include <string>
#include <vector>

#include "region_geometry.hpp"
#include "screwdem/core/constants.hpp"
#include "screwdem/core/error.hpp"
#include "screwdem/scene/size_moments.hpp"

namespace screwdem::sim {

namespace {

/// Loose solid fraction of the first placement (random sequential addition places it at once).
constexpr double loose_fraction = 0.2;
/// FIRE parameters (Bitzek et al. 2006, table I; unit mass and unit stiffness, so time is in units
/// of sqrt(m/k)): initial and largest step, N_delay, f_inc, f_dec, α_start, f_α.
constexpr double fire_dt0 = 0.05, fire_dt_max = 0.25, fire_inc = 1.1, fire_dec = 0.5, fire_alpha0 = 0.1,
                 fire_falpha = 0.99;
constexpr int fire_delay = 5;
/// FIRE iterations allowed to relax one growth step, and the last one (s = 1). A step that needs
/// more is jammed: the region holds no more at this tolerance.
constexpr std::uint64_t stage_cap = 20000, final_cap = 60000;

/// Faces of the region that confine the particles. Along a periodic axis that the region spans
/// from face to face it has none: its images tile the axis.
struct RegionWalls {
    scene::Region g;
    std::array<bool, 3> open_axis{false, false, false};  ///< box region: no faces normal to axis k
    bool open_ends = false;                               ///< cylinder: no end faces
    Vec3 a, e1, e2;                                       ///< cylinder axis and a perpendicular basis
};

RegionWalls region_walls(const scene::Region& g, const domain::Box& box) {
    RegionWalls w;
    w.g = g;
    const double eps = 1e-9 * std::max(1.0, norm(box.hi - box.lo));
    if (g.kind == scene::Region::Kind::box) {
        for (int k = 0; k < 3; ++k)
            w.open_axis[k] = box.periodic(k) && std::abs(g.lo[k] - box.lo[k]) < eps && std::abs(g.hi[k] - box.hi[k]) < eps;
    } else {
        w.a = normalized(g.axis_dir);
        detail::perpendicular_basis(w.a, w.e1, w.e2);
        for (int k = 0; k < 3; ++k)
            if (box.periodic(k) && std::abs(std::abs(w.a[k]) - 1.0) < 1e-12 && std::abs(g.length - box.length(k)) < eps)
                w.open_ends = true;
    }
    return w;
}

/// Calls f(δ, n) for each face of the region that a sphere (x, r) overlaps by δ > 0, n the unit
/// normal pointing back into the region.
template <class F>
void region_contacts(const RegionWalls& w, const Vec3& x, double r, F&& f) {
    const scene::Region& g = w.g;
    if (g.kind == scene::Region::Kind::box) {
        for (int k = 0; k < 3; ++k) {
            if (w.open_axis[k]) continue;
            Vec3 n;
            n[k] = 1.0;
            if (const double d = r - (x[k] - g.lo[k]); d > 0) f(d, n);
            if (const double d = r - (g.hi[k] - x[k]); d > 0) f(d, -1.0 * n);
        }
        return;
    }
    const Vec3 d = x - g.axis_point;
    const double s = dot(d, w.a);
    const Vec3 rho = d - w.a * s;
    const double rad = norm(rho);
    const Vec3 u = rad > 1e-300 ? rho * (1.0 / rad) : w.e1;
    if (const double o = r - (g.radius - rad); o > 0) f(o, -1.0 * u);
    if (g.inner_radius > 0)
        if (const double o = r - (rad - g.inner_radius); o > 0) f(o, u);
    if (!w.open_ends) {
        if (const double o = r - s; o > 0) f(o, w.a);
        if (const double o = r - (g.length - s); o > 0) f(o, -1.0 * w.a);
    }
}

/// Axis-aligned bounds of a region [m].
void bounds_of(const scene::Region& g, Vec3& lo, Vec3& hi) {
    if (g.kind == scene::Region::Kind::box) {
        lo = g.lo;
        hi = g.hi;
        return;
    }
    const Vec3 a = normalized(g.axis_dir);
    const Vec3 p0 = g.axis_point, p1 = g.axis_point + a * g.length;
    for (int k = 0; k < 3; ++k) {
        const double ext = g.radius * std::sqrt(std::max(0.0, 1.0 - a[k] * a[k]));
        lo[k] = std::min(p0[k], p1[k]) - ext;
        hi[k] = std::max(p0[k], p1[k]) + ext;
    }
}

/// Volume of the region outside every solid mesh, from a stratified sample of points (one
/// jittered point per cell of an n³ grid in coordinates uniform in volume). Returns the estimate
/// and sets `error` to the binomial standard error, an upper bound for stratified sampling.
double free_volume_of(const scene::Region& g, const ClearancePredicate& clear, std::mt19937_64& rng, double& error) {
    const double v = g.volume();
    error = 0.0;
    if (!clear) return v;
    constexpr int n = 32;
    std::uniform_real_distribution<double> u01(0.0, 1.0);
    Vec3 a, e1, e2;
    if (g.kind == scene::Region::Kind::cylinder) {
        a = normalized(g.axis_dir);
        detail::perpendicular_basis(a, e1, e2);
    }
    std::uint64_t free = 0, total = 0;
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < n; ++j)
            for (int k = 0; k < n; ++k) {
                const double q0 = (i + u01(rng)) / n, q1 = (j + u01(rng)) / n, q2 = (k + u01(rng)) / n;
                Vec3 x;
                if (g.kind == scene::Region::Kind::box) {
                    x = g.lo + Vec3{(g.hi.x - g.lo.x) * q0, (g.hi.y - g.lo.y) * q1, (g.hi.z - g.lo.z) * q2};
                } else {
                    const double ri2 = g.inner_radius * g.inner_radius;
                    const double rad = std::sqrt(ri2 + (g.radius * g.radius - ri2) * q0);  // uniform in area
                    const double th = 2.0 * pi * q1;
                    x = g.axis_point + a * (g.length * q2) + e1 * (rad * std::cos(th)) + e2 * (rad * std::sin(th));
                }
                ++total;
                if (clear(x, 0.0)) ++free;
            }
    const double p = static_cast<double>(free) / static_cast<double>(total);
    error = v * std::sqrt(p * (1.0 - p) / static_cast<double>(total));
    return v * p;
}

/// Uniform bins of the mesh triangles (world frame), for the contact candidates of a particle.
class TriangleBins {
public:
    TriangleBins(const std::vector<walls::TriangleGeometry>& tris, const Vec3& lo, const Vec3& hi, double cell)
        : tris_(tris), lo_(lo), cell_(cell) {
        for (int k = 0; k < 3; ++k) n_[k] = std::max(1, static_cast<int>(std::ceil((hi[k] - lo[k]) / cell)));
        std::vector<std::vector<std::uint32_t>> bins(static_cast<std::size_t>(n_[0]) * n_[1] * n_[2]);
        for (std::size_t t = 0; t < tris.size(); ++t) {
            const auto& tr = tris[t];
            const Vec3 b = tr.a + tr.ab, c = tr.a + tr.ac;
            int c0[3], c1[3];
            bool outside = false;
            for (int k = 0; k < 3; ++k) {
                const double mn = std::min({tr.a[k], b[k], c[k]}), mx = std::max({tr.a[k], b[k], c[k]});
                if (mx < lo[k] || mn > hi[k]) outside = true;
                c0[k] = clamp_cell(mn, k);
                c1[k] = clamp_cell(mx, k);
            }
            if (outside) continue;
            for (int i = c0[0]; i <= c1[0]; ++i)
                for (int j = c0[1]; j <= c1[1]; ++j)
                    for (int k = c0[2]; k <= c1[2]; ++k) bins[index(i, j, k)].push_back(static_cast<std::uint32_t>(t));
        }
        offset_.assign(bins.size() + 1, 0);
        for (std::size_t c = 0; c < bins.size(); ++c) offset_[c + 1] = offset_[c] + static_cast<std::uint32_t>(bins[c].size());
        for (const auto& b : bins) item_.insert(item_.end(), b.begin(), b.end());
        stamp_.assign(tris.size(), 0);
    }

    /// Appends the triangles within `reach` of x to out.
    void near(const Vec3& x, double reach, std::vector<std::uint32_t>& out) {
        if (tris_.empty()) return;
        ++visit_;
        int c0[3], c1[3];
        for (int k = 0; k < 3; ++k) {
            c0[k] = clamp_cell(x[k] - reach, k);
            c1[k] = clamp_cell(x[k] + reach, k);
        }
        for (int i = c0[0]; i <= c1[0]; ++i)
            for (int j = c0[1]; j <= c1[1]; ++j)
                for (int k = c0[2]; k <= c1[2]; ++k) {
                    const std::size_t c = index(i, j, k);
                    for (std::uint32_t q = offset_[c]; q < offset_[c + 1]; ++q) {
                        const std::uint32_t t = item_[q];
                        if (stamp_[t] == visit_) continue;
                        stamp_[t] = visit_;
                        if (norm2(walls::closest_point(tris_[t], x).point - x) < reach * reach) out.push_back(t);
                    }
                }
    }

private:
    int clamp_cell(double v, int k) const {
        return std::clamp(static_cast<int>(std::floor((v - lo_[k]) / cell_)), 0, n_[k] - 1);
    }
    std::size_t index(int i, int j, int k) const {
        return (static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i;
    }
    const std::vector<walls::TriangleGeometry>& tris_;
    Vec3 lo_;
    double cell_;
    int n_[3] = {1, 1, 1};
    std::vector<std::uint32_t> offset_, item_;
    std::vector<std::uint64_t> stamp_;
    std::uint64_t visit_ = 0;
};

/// Soft frictionless spheres of radii s a_i confined by the region and the triangles; particles
/// [0, fixed) are immobile obstacles.
class Packing {
public:
    Packing(std::vector<Vec3> x, std::vector<double> a, std::size_t fixed, const domain::Box& box, RegionWalls walls,
            const std::vector<walls::TriangleGeometry>& tris, double a_max, double a_mean)
        : x_(std::move(x)), a_(std::move(a)), fixed_(fixed), box_(box), walls_(std::move(walls)), tris_(tris),
          skin_(0.3 * a_mean), a_max_(a_max), f_(x_.size()), v_(x_.size()) {
        Vec3 lo, hi;
        bounds_of(walls_.g, lo, hi);
        const double m = 2.0 * a_max + skin_;
        bins_ = std::make_unique<TriangleBins>(tris_, lo - Vec3{m, m, m}, hi + Vec3{m, m, m}, m);
    }

    /// Minimises U at scale s until the largest overlap ratio is below tol or `cap` iterations;
    /// returns the iterations used and sets `ratio` to the largest overlap ratio reached.
    std::uint64_t relax(double s, double tol, std::uint64_t cap, double& ratio) {
        std::fill(v_.begin(), v_.end(), Vec3{});
        double dt = fire_dt0, alpha = fire_alpha0;
        int positive = 0;
        for (std::uint64_t it = 0;; ++it) {
            if (needs_build(s)) build(s);
            ratio = forces(s);
            if (ratio < tol || it >= cap) return it;
            // FIRE with semi-implicit Euler, Guénolé et al. (2020), algorithm 2.
            double p = 0.0, vv = 0.0, ff = 0.0;
            for (std::size_t i = fixed_; i < x_.size(); ++i) p += dot(f_[i], v_[i]);
            if (it == 0) {
                // at rest: nothing to judge yet
            } else if (p > 0) {
                if (++positive > fire_delay) {
                    dt = std::min(dt * fire_inc, fire_dt_max);
                    alpha *= fire_falpha;
                }
            } else {
                positive = 0;
                dt *= fire_dec;
                alpha = fire_alpha0;
                for (std::size_t i = fixed_; i < x_.size(); ++i) {
                    x_[i] = box_.wrap(x_[i] - v_[i] * (0.5 * dt));
                    v_[i] = Vec3{};
                }
            }
            for (std::size_t i = fixed_; i < x_.size(); ++i) {
                v_[i] += f_[i] * dt;
                vv += norm2(v_[i]);
                ff += norm2(f_[i]);
            }
            const double mix = ff > 0 ? alpha * std::sqrt(vv / ff) : 0.0;
            for (std::size_t i = fixed_; i < x_.size(); ++i) {
                v_[i] = v_[i] * (1.0 - alpha) + f_[i] * mix;
                Vec3 step = v_[i] * dt;
                // No particle moves more than a tenth of its radius per iteration (a flight is
                // thinner than a diameter: a particle must never be pushed through it).
                const double cap_step = 0.1 * s * a_[i], len = norm(step);
                if (len > cap_step) step = step * (cap_step / len);
                x_[i] = box_.wrap(x_[i] + step);
            }
        }
    }

    /// Largest overlap ratio at scale s, also computing the forces.
    double forces(double s) {
        std::fill(f_.begin(), f_.end(), Vec3{});
        double worst = 0.0;
        for (std::size_t i = 0; i + 1 < pair_offset_.size(); ++i) {
            const double ri = s * a_[i];
            for (std::uint32_t q = pair_offset_[i]; q < pair_offset_[i + 1]; ++q) {
                const std::uint32_t j = pair_j_[q];
                const double rj = s * a_[j];
                const Vec3 d = box_.minimum_image(x_[j], x_[i]);
                const double dist2 = norm2(d), sum = ri + rj;
                if (dist2 >= sum * sum) continue;
                const double dist = std::sqrt(dist2);
                const double delta = sum - dist;
                const Vec3 n = dist > 1e-300 ? d * (1.0 / dist) : Vec3{1, 0, 0};
                f_[i] -= n * delta;
                f_[j] += n * delta;
                worst = std::max(worst, delta / std::min(ri, rj));
            }
        }
        for (std::size_t i = fixed_; i < x_.size(); ++i) {
            const double r = s * a_[i];
            auto wall = [&](double delta, const Vec3& n) {
                f_[i] += n * delta;
                worst = std::max(worst, delta / r);
            };
            region_contacts(walls_, x_[i], r, wall);
            for (std::uint32_t q = tri_offset_[i - fixed_]; q < tri_offset_[i - fixed_ + 1]; ++q) {
                const auto& t = tris_[tri_id_[q]];
                const Vec3 d = x_[i] - walls::closest_point(t, x_[i]).point;
                const double dist2 = norm2(d);
                if (dist2 >= r * r) continue;
                const double dist = std::sqrt(dist2);
                wall(r - dist, dist > 1e-300 ? d * (1.0 / dist) : t.normal);
            }
        }
        return worst;
    }

    const std::vector<Vec3>& positions() const { return x_; }

private:
    /// A pair or a triangle farther than the skin at the last build cannot touch until the
    /// displacements plus the radius growth since then exceed the skin.
    bool needs_build(double s) const {
        if (pair_offset_.empty()) return true;
        double disp = 0.0;
        for (std::size_t i = fixed_; i < x_.size(); ++i) disp = std::max(disp, norm2(box_.minimum_image(x_[i], x_build_[i])));
        return 2.0 * std::sqrt(disp) + 2.0 * (s - s_build_) * a_max_ > skin_;
    }

    void build(double s) {
        x_build_ = x_;
        s_build_ = s;
        const double cell = 2.0 * s * a_max_ + skin_;
        Vec3 lo{1e300, 1e300, 1e300}, hi{-1e300, -1e300, -1e300};
        for (const Vec3& p : x_)
            for (int k = 0; k < 3; ++k) {
                lo[k] = std::min(lo[k], p[k]);
                hi[k] = std::max(hi[k], p[k]);
            }
        int n[3];
        double width[3];
        bool wraps[3];
        for (int k = 0; k < 3; ++k) {
            wraps[k] = box_.periodic(k) && box_.length(k) >= 3.0 * cell;
            if (box_.periodic(k)) {
                lo[k] = box_.lo[k];
                n[k] = wraps[k] ? static_cast<int>(box_.length(k) / cell) : 1;
                width[k] = box_.length(k) / n[k];
            } else {
                n[k] = std::max(1, static_cast<int>((hi[k] - lo[k]) / cell) + 1);
                width[k] = cell;
            }
        }
        auto cell_of = [&](const Vec3& p, int k) {
            return std::clamp(static_cast<int>(std::floor((p[k] - lo[k]) / width[k])), 0, n[k] - 1);
        };
        const std::size_t cells = static_cast<std::size_t>(n[0]) * n[1] * n[2];
        std::vector<std::uint32_t> start(cells + 1, 0), item(x_.size()), cell_id(x_.size());
        for (std::size_t i = 0; i < x_.size(); ++i) {
            cell_id[i] = static_cast<std::uint32_t>((static_cast<std::size_t>(cell_of(x_[i], 2)) * n[1] + cell_of(x_[i], 1)) * n[0] +
                                                    cell_of(x_[i], 0));
            ++start[cell_id[i] + 1];
        }
        for (std::size_t c = 0; c < cells; ++c) start[c + 1] += start[c];
        std::vector<std::uint32_t> fill(start.begin(), start.end() - 1);
        for (std::size_t i = 0; i < x_.size(); ++i) item[fill[cell_id[i]]++] = static_cast<std::uint32_t>(i);

        pair_offset_.assign(1, 0);
        pair_j_.clear();
        for (std::size_t i = 0; i < x_.size(); ++i) {
            const int ci[3] = {cell_of(x_[i], 0), cell_of(x_[i], 1), cell_of(x_[i], 2)};
            const double ri = s * a_[i];
            for (int dz = -1; dz <= 1; ++dz)
                for (int dy = -1; dy <= 1; ++dy)
                    for (int dx = -1; dx <= 1; ++dx) {
                        const int off[3] = {dx, dy, dz};
                        int c[3];
                        bool skip = false;
                        for (int k = 0; k < 3; ++k) {
                            c[k] = ci[k] + off[k];
                            if (n[k] == 1 && off[k] != 0) skip = true;  // one cell spans the axis: visit it once
                            if (wraps[k]) c[k] = (c[k] + n[k]) % n[k];
                            else if (c[k] < 0 || c[k] >= n[k]) skip = true;
                        }
                        if (skip) continue;
                        const std::size_t cc = (static_cast<std::size_t>(c[2]) * n[1] + c[1]) * n[0] + c[0];
                        for (std::uint32_t q = start[cc]; q < start[cc + 1]; ++q) {
                            const std::uint32_t j = item[q];
                            if (j <= i || j < fixed_) continue;  // each pair once; obstacles do not meet each other
                            const double reach = ri + s * a_[j] + skin_;
                            if (norm2(box_.minimum_image(x_[j], x_[i])) < reach * reach) pair_j_.push_back(j);
                        }
                    }
            pair_offset_.push_back(static_cast<std::uint32_t>(pair_j_.size()));
        }
        tri_offset_.assign(1, 0);
        tri_id_.clear();
        for (std::size_t i = fixed_; i < x_.size(); ++i) {
            bins_->near(x_[i], s * a_[i] + skin_, tri_id_);
            tri_offset_.push_back(static_cast<std::uint32_t>(tri_id_.size()));
        }
    }

    std::vector<Vec3> x_;
    std::vector<double> a_;
    std::size_t fixed_;
    const domain::Box& box_;
    RegionWalls walls_;
    const std::vector<walls::TriangleGeometry>& tris_;
    double skin_, a_max_;
    std::vector<Vec3> f_, v_, x_build_;
    double s_build_ = 0.0;
    std::vector<std::uint32_t> pair_offset_, pair_j_, tri_offset_, tri_id_;
    std::unique_ptr<TriangleBins> bins_;
};

/// True if the ray x + t d (t > 0, d a unit vector) leaves the domain through an open boundary
/// before it meets a mesh triangle or a wall boundary. Along a periodic axis the ray re-enters
/// through the opposite face; one that wraps `max_wraps` times without leaving is bounded.
bool ray_escapes(Vec3 x, const Vec3& d, const domain::Box& box, const std::vector<walls::TriangleGeometry>& tris) {
    constexpr int max_wraps = 64;
    x = box.wrap(x);
    for (int wrap = 0; wrap < max_wraps; ++wrap) {
        double t_exit = 1e300;
        int axis = -1;
        for (int k = 0; k < 3; ++k) {
            if (std::abs(d[k]) < 1e-12) continue;
            const double t = ((d[k] > 0 ? box.hi[k] : box.lo[k]) - x[k]) / d[k];
            if (t < t_exit) {
                t_exit = t;
                axis = k;
            }
        }
        if (axis < 0) return false;
        // Möller & Trumbore (1997, J. Graph. Tools 2:21): the ray meets triangle (a, ab, ac) at
        // t = (q·ac)/(p·ab) when the barycentric coordinates u, v ≥ 0 and u + v ≤ 1.
        for (const auto& tr : tris) {
            const Vec3 p = cross(d, tr.ac);
            const double det = dot(tr.ab, p);
            if (std::abs(det) < 1e-30) continue;
            const double inv = 1.0 / det;
            const Vec3 s = x - tr.a;
            const double u = dot(s, p) * inv;
            if (u < 0.0 || u > 1.0) continue;
            const Vec3 q = cross(s, tr.ab);
            const double v = dot(d, q) * inv;
            if (v < 0.0 || u + v > 1.0) continue;
            const double t = dot(tr.ac, q) * inv;
            if (t > 0.0 && t <= std::max(t_exit, 0.0)) return false;
        }
        if (box.boundary[axis] == domain::Boundary::walls) return false;
        if (box.boundary[axis] == domain::Boundary::open) return true;
        x = x + d * t_exit;
        x[axis] = d[axis] > 0 ? box.lo[axis] : box.hi[axis];
    }
    return false;
}

/// One face of a region: rays start inside the region (half-way across it, so a mesh that lies
/// just inside the face, such as a faceted barrel inscribed in the region's cylinder, is met) and
/// run along the face's outward normal.
struct FaceRays {
    std::string name;
    std::vector<Vec3> start, direction;
};

std::string metres(double v) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.6g", v);
    return buf;
}

std::vector<FaceRays> face_rays(const RegionWalls& w) {
    const scene::Region& g = w.g;
    std::vector<FaceRays> faces;
    constexpr int n = 5;
    const char* axis_name[3] = {"x", "y", "z"};
    if (g.kind == scene::Region::Kind::box) {
        const Vec3 mid = (g.lo + g.hi) * 0.5;
        for (int k = 0; k < 3; ++k) {
            if (w.open_axis[k]) continue;
            const int k1 = (k + 1) % 3, k2 = (k + 2) % 3;
            for (int side = -1; side <= 1; side += 2) {
                FaceRays f;
                f.name = std::string(side > 0 ? "+" : "-") + axis_name[k] + " face (" + axis_name[k] + " = " +
                         metres(side > 0 ? g.hi[k] : g.lo[k]) + " m)";
                Vec3 dir;
                dir[k] = side;
                for (int i = 0; i < n; ++i)
                    for (int j = 0; j < n; ++j) {
                        Vec3 x = mid;
                        x[k1] = g.lo[k1] + (g.hi[k1] - g.lo[k1]) * (i + 0.5) / n;
                        x[k2] = g.lo[k2] + (g.hi[k2] - g.lo[k2]) * (j + 0.5) / n;
                        f.start.push_back(x);
                        f.direction.push_back(dir);
                    }
                faces.push_back(std::move(f));
            }
        }
        return faces;
    }
    constexpr int angles = 12;
    const double r_mid = 0.5 * (g.inner_radius + g.radius);
    FaceRays outer{"outer (radius " + metres(g.radius) + " m) face", {}, {}};
    FaceRays inner{"inner (radius " + metres(g.inner_radius) + " m) face", {}, {}};
    for (int i = 0; i < n; ++i)
        for (int j = 0; j < angles; ++j) {
            const double th = 2.0 * pi * (j + 0.5) / angles;
            const Vec3 u = w.e1 * std::cos(th) + w.e2 * std::sin(th);
            const Vec3 x = g.axis_point + w.a * (g.length * (i + 0.5) / n) + u * r_mid;
            outer.start.push_back(x);
            outer.direction.push_back(u);
            inner.start.push_back(x);
            inner.direction.push_back(-1.0 * u);
        }
    faces.push_back(std::move(outer));
    if (g.inner_radius > 0) faces.push_back(std::move(inner));
    if (!w.open_ends)
        for (int side = -1; side <= 1; side += 2) {
            FaceRays f{side > 0 ? "far end face (axis_point + length axis_dir)" : "near end face (at axis_point)", {}, {}};
            for (int i = 0; i < n; ++i)
                for (int j = 0; j < angles; ++j) {
                    const double th = 2.0 * pi * (j + 0.5) / angles;
                    const double rad = std::sqrt(g.inner_radius * g.inner_radius +
                                                 (g.radius * g.radius - g.inner_radius * g.inner_radius) * (i + 0.5) / n);
                    f.start.push_back(g.axis_point + w.a * (0.5 * g.length) + (w.e1 * std::cos(th) + w.e2 * std::sin(th)) * rad);
                    f.direction.push_back(w.a * static_cast<double>(side));
                }
            faces.push_back(std::move(f));
        }
    return faces;
}

/// The packing is confined by the region's faces only while it is grown; once the run starts,
/// only meshes, domain walls, periodic images and gravity hold it. A face beyond which nothing
/// stands lets the packed particles (pressed together to the overlap tolerance) spread out and
/// leave the domain: a silently wrong start. A face counts as open when more than half of its
/// rays that gravity does not oppose (rays with an upward component are held by gravity) leave
/// the domain through an open boundary without meeting a mesh or a wall; so a small outlet in
/// a barrel or a hopper's open top does not make its region open, a missing barrel does.
void require_closed_region(const scene::InsertionSpec& spec, const RegionWalls& w, const domain::Box& box,
                           const std::vector<walls::TriangleGeometry>& tris, const Vec3& gravity) {
    for (const FaceRays& f : face_rays(w)) {
        int counted = 0, escaped = 0;
        for (std::size_t i = 0; i < f.start.size(); ++i) {
            if (dot(f.direction[i], gravity) < 0.0) continue;  // upward: gravity holds the packing
            ++counted;
            escaped += ray_escapes(f.start[i], f.direction[i], box, tris);
        }
        if (counted > 0 && 2 * escaped > counted)
            throw InputError(spec.region.where, "insertion.region",
                             "the [[insertion]] region of method = \"dense\" is not closed: nothing bounds its " + f.name +
                                 " (" + std::to_string(escaped) + " of " + std::to_string(counted) +
                                 " rays from inside the region through that face leave the domain through an open "
                                 "boundary without meeting a mesh or a wall); the region's faces confine the "
                                 "particles only while they are packed, so at the start of the run the packing "
                                 "would spread out and leave the domain",
                             "bound the region on that side by a mesh (a barrel, a closed box) or a domain wall "
                             "(domain.boundary = \"walls\" on that axis), make that axis periodic with the region "
                             "spanning the domain along it, or use method = \"random\"");
    }
}

std::string fraction_text(double phi) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.4f", phi);
    return buf;
}

}  // namespace

DenseFillReport dense_fill(particles::ParticleStore& store, const scene::InsertionSpec& spec,
                           std::uint32_t material_index, double density, const domain::Box& box,
                           const std::vector<walls::TriangleGeometry>& triangles, const ClearancePredicate& clear,
                           const Vec3& gravity, std::uint64_t& next_id, std::mt19937_64& rng) {
    require_closed_region(spec, region_walls(spec.region, box), box, triangles, gravity);
    DenseFillReport rep;
    rep.region_volume = spec.region.volume();
    rep.free_volume = free_volume_of(spec.region, clear, rng, rep.free_volume_error);
    if (!(rep.free_volume > 0.0))
        throw InputError(spec.region.where, "insertion.region",
                         "the dense fill region has no free volume: every sample point lies inside a solid mesh",
                         "move the region out of the solid (the screw), or enlarge it");

    // 1. Final radii, until their volume reaches the target (the last one rounds to the nearer).
    const SizeSampler sizes(spec.size);
    const double target = spec.volume_fraction * rep.free_volume;
    std::vector<double> radii;
    for (;;) {
        const double r = sizes.sample(rng), v = 4.0 / 3.0 * pi * r * r * r;
        if (rep.inserted_volume + 0.5 * v > target) break;
        radii.push_back(r);
        rep.inserted_volume += v;
    }
    if (radii.empty())
        throw InputError(spec.where, "insertion.volume_fraction",
                         "the dense fill target holds no particle: volume_fraction x free volume " +
                             std::to_string(target) + " m^3 is below half a particle",
                         "raise volume_fraction or enlarge the region");
    const double a_max = *std::max_element(radii.begin(), radii.end());
    double a_mean = 0.0;
    for (double r : radii) a_mean += r / static_cast<double>(radii.size());

    // Obstacles: the particles already present near the region.
    Vec3 lo, hi;
    bounds_of(spec.region, lo, hi);
    const double margin = 2.0 * std::max(a_max, [&] { double m = 0; for (double q : store.radius) m = std::max(m, q); return m; }()) + a_mean;
    std::vector<Vec3> x;
    std::vector<double> a;
    for (std::size_t i = 0; i < store.size(); ++i) {
        const Vec3& p = store.position[i];
        bool near = true;
        for (int k = 0; k < 3; ++k)
            if (!box.periodic(k) && (p[k] < lo[k] - margin || p[k] > hi[k] + margin)) near = false;
        if (!near) continue;
        x.push_back(p);
        a.push_back(store.radius[i]);
    }
    const std::size_t fixed = x.size();

    // 2. Loose placement at radii s0 a_i; a region crowded by meshes may need a smaller s0.
    double s0 = std::min(1.0, std::cbrt(loose_fraction / spec.volume_fraction));
    for (int attempt = 0;; ++attempt) {
        detail::OverlapGrid grid(2.0 * std::max(a_max, margin));
        for (std::size_t i = 0; i < fixed; ++i) grid.add(x[i], a[i]);
        std::vector<Vec3> placed;
        bool ok = true;
        for (double ai : radii) {
            const double r = s0 * ai;
            bool done = false;
            for (int t = 0; t < 5000 && !done; ++t) {
                Vec3 c;
                if (!detail::sample_centre(spec.region, r, rng, c)) break;
                c = box.wrap(c);
                if (!detail::inside_box(box, c, r) || grid.overlaps(c, r, box) || (clear && !clear(c, r))) continue;
                grid.add(c, r);
                placed.push_back(c);
                done = true;
            }
            if (!done) {
                ok = false;
                break;
            }
        }
        if (ok) {
            x.insert(x.end(), placed.begin(), placed.end());
            break;
        }
        if (attempt == 8)
            throw InputError(spec.where, "insertion",
                             "the dense fill could not place its particles even at " + fraction_text(s0) +
                                 " of their radii (random sequential addition)",
                             "enlarge the region, or check that the meshes leave room inside it");
        s0 *= 0.85;
    }
    for (double r : radii) a.push_back(r);

    // 3. Growth: s from s0 to 1, each step relaxed; the step adapts to how hard the relaxation was.
    Packing pack(std::move(x), std::move(a), fixed, box, region_walls(spec.region, box), triangles, a_max, a_mean);
    const double tol = spec.overlap_tolerance;
    double s = s0, growth = 0.05, ratio = 0.0;
    for (;;) {
        const bool last = s >= 1.0;
        const std::uint64_t cap = last ? final_cap : stage_cap;
        const std::uint64_t used = pack.relax(s, last ? tol : std::max(tol, 0.01), cap, ratio);
        rep.iterations += used;
        ++rep.growth_steps;
        if (used >= cap) {
            const double phi = s * s * s * rep.inserted_volume / rep.free_volume;
            throw InputError(spec.where, "insertion.volume_fraction",
                             "the dense fill jammed at solid fraction " + fraction_text(phi) +
                                 " of the region's free volume: the overlaps did not relax below " +
                                 (last ? fraction_text(tol) : fraction_text(std::max(tol, 0.01))) +
                                 " of the radius (largest " + fraction_text(ratio) + ") in " + std::to_string(cap) +
                                 " iterations; the target " + fraction_text(rep.inserted_volume / rep.free_volume) +
                                 " is more than this region holds",
                             "lower volume_fraction to " + fraction_text(0.98 * phi) +
                                 " or below, raise overlap_tolerance, or widen the region (walls lower the packing "
                                 "a region holds)");
        }
        if (last) break;
        // Slow compression packs denser (the jamming fraction rises as the compression rate falls,
        // O'Hern et al. 2003 §III; Lubachevsky & Stillinger 1990): large steps while the packing
        // is loose, steps of ≤ 0.3 % in radius (1 % in φ) once it nears jamming.
        const double phi_now = s * s * s * rep.inserted_volume / rep.free_volume;
        const double largest = phi_now < 0.35 ? 0.1 : (phi_now < 0.48 ? 0.02 : 0.003);
        if (used < 100) growth = std::min(largest, growth * 1.5);
        else if (used > 1000) growth = std::max(1e-3, growth * 0.5);
        growth = std::min(growth, largest);
        s = std::min(1.0, s * (1.0 + growth));
    }
    rep.max_overlap_ratio = ratio;
    rep.volume_fraction = rep.inserted_volume / rep.free_volume;
    const auto& pos = pack.positions();
    for (std::size_t i = fixed; i < pos.size(); ++i) {
        store.add(next_id++, box.wrap(pos[i]), spec.velocity, {}, radii[i - fixed], density, material_index);
        ++rep.inserted;
    }
    return rep;
}

}  // namespace screwdem::sim
