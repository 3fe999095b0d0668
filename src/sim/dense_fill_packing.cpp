// The packing of the dense fill: the region's faces, mesh triangles in bins, and the FIRE
// relaxation of the harmonic overlap energy at a given radius scale.
#include "dense_fill_packing.hpp"

#include <algorithm>
#include <cmath>

#include "region_geometry.hpp"

namespace screwdem::sim::detail {

namespace {

/// FIRE parameters (Bitzek et al. 2006, table I; unit mass and unit stiffness, so time is in units
/// of sqrt(m/k)): initial and largest step, N_delay, f_inc, f_dec, α_start, f_α.
constexpr double fire_dt0 = 0.05, fire_dt_max = 0.25, fire_inc = 1.1, fire_dec = 0.5, fire_alpha0 = 0.1,
                 fire_falpha = 0.99;
constexpr int fire_delay = 5;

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

}  // namespace

RegionWalls region_walls(const scene::Region& g, const domain::Box& box) {
    RegionWalls w;
    w.g = g;
    const double eps = 1e-9 * std::max(1.0, norm(box.hi - box.lo));
    if (g.kind == scene::Region::Kind::box) {
        for (int k = 0; k < 3; ++k)
            w.open_axis[k] = box.periodic(k) && std::abs(g.lo[k] - box.lo[k]) < eps &&
                             std::abs(g.hi[k] - box.hi[k]) < eps;
    } else {
        w.a = normalized(g.axis_dir);
        detail::perpendicular_basis(w.a, w.e1, w.e2);
        for (int k = 0; k < 3; ++k)
            if (box.periodic(k) && std::abs(std::abs(w.a[k]) - 1.0) < 1e-12 && std::abs(g.length - box.length(k)) < eps)
                w.open_ends = true;
    }
    return w;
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
        for (std::size_t c = 0; c < bins.size(); ++c)
            offset_[c + 1] = offset_[c] + static_cast<std::uint32_t>(bins[c].size());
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
    std::size_t index(int i, int j, int k) const { return (static_cast<std::size_t>(k) * n_[1] + j) * n_[0] + i; }
    const std::vector<walls::TriangleGeometry>& tris_;
    Vec3 lo_;
    double cell_;
    int n_[3] = {1, 1, 1};
    std::vector<std::uint32_t> offset_, item_;
    std::vector<std::uint64_t> stamp_;
    std::uint64_t visit_ = 0;
};

Packing::Packing(std::vector<Vec3> x, std::vector<double> a, std::size_t fixed, const domain::Box& box,
                 RegionWalls walls, const std::vector<walls::TriangleGeometry>& tris, double a_max, double a_mean)
    : x_(std::move(x)),
      a_(std::move(a)),
      fixed_(fixed),
      box_(box),
      walls_(std::move(walls)),
      tris_(tris),
      skin_(0.3 * a_mean),
      a_max_(a_max),
      f_(x_.size()),
      v_(x_.size()) {
    Vec3 lo, hi;
    bounds_of(walls_.g, lo, hi);
    const double m = 2.0 * a_max + skin_;
    bins_ = std::make_unique<TriangleBins>(tris_, lo - Vec3{m, m, m}, hi + Vec3{m, m, m}, m);
}

Packing::~Packing() = default;

std::uint64_t Packing::relax(double s, double tol, std::uint64_t cap, double& ratio) {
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

double Packing::forces(double s) {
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

/// A pair or a triangle farther than the skin at the last build cannot touch until the
/// displacements plus the radius growth since then exceed the skin.
bool Packing::needs_build(double s) const {
    if (pair_offset_.empty()) return true;
    double disp = 0.0;
    for (std::size_t i = fixed_; i < x_.size(); ++i)
        disp = std::max(disp, norm2(box_.minimum_image(x_[i], x_build_[i])));
    return 2.0 * std::sqrt(disp) + 2.0 * (s - s_build_) * a_max_ > skin_;
}

/// The pairs (cells of the largest reach) and the triangles within the skin of each sphere at scale s.
void Packing::build(double s) {
    x_build_ = x_;
    s_build_ = s;
    build_pairs(s);
    tri_offset_.assign(1, 0);
    tri_id_.clear();
    for (std::size_t i = fixed_; i < x_.size(); ++i) {
        bins_->near(x_[i], s * a_[i] + skin_, tri_id_);
        tri_offset_.push_back(static_cast<std::uint32_t>(tri_id_.size()));
    }
}

/// Rows of the pairs within the skin at scale s (each pair once, under the smaller index; obstacles
/// do not meet each other), from a cell list of the spheres.
void Packing::build_pairs(double s) {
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
        cell_id[i] = static_cast<std::uint32_t>(
            (static_cast<std::size_t>(cell_of(x_[i], 2)) * n[1] + cell_of(x_[i], 1)) * n[0] + cell_of(x_[i], 0));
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
}

}  // namespace screwdem::sim::detail
