#include "screwdem/cg/coarse_grainer.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>

#include "screwdem/core/constants.hpp"

namespace screwdem::cg {

namespace {

constexpr std::size_t max_quadrature = 32;

/// Gauss-Legendre nodes and weights mapped to [0, 1] (Abramowitz & Stegun 25.4.29), n = 1..32.
struct GaussLegendre {
    std::vector<double> s, w;
};

const std::vector<GaussLegendre>& gauss_legendre() {
    static const std::vector<GaussLegendre> tables = [] {
        std::vector<GaussLegendre> t(max_quadrature + 1);
        for (std::size_t n = 1; n <= max_quadrature; ++n) {
            for (std::size_t i = 0; i < n; ++i) {
                double x = std::cos(pi * (double(i) + 0.75) / (double(n) + 0.5));
                double dp = 1.0;
                for (int it = 0; it < 100; ++it) {
                    double p0 = 1.0, p1 = x;
                    for (std::size_t k = 2; k <= n; ++k) {
                        const double p2 = ((2.0 * double(k) - 1.0) * x * p1 - (double(k) - 1.0) * p0) / double(k);
                        p0 = p1;
                        p1 = p2;
                    }
                    dp = double(n) * (x * p1 - p0) / (x * x - 1.0);
                    const double dx = p1 / dp;
                    x -= dx;
                    if (std::abs(dx) < 1e-16) break;
                }
                t[n].s.push_back(0.5 * (x + 1.0));
                t[n].w.push_back(1.0 / ((1.0 - x * x) * dp * dp));  // (2/((1-x²)P'²)) / 2
            }
        }
        return t;
    }();
    return tables;
}

// Index of the cell containing coordinate v on an axis starting at lo with width dx (may be
// outside [0, n)).
long cell_of(double v, double lo, double dx) {
    // Clamped so that far-away (or non-finite) positions cannot overflow the conversion.
    const double j = std::floor((v - lo) / dx);
    return j > 1e15 ? long(1e15) : (j < -1e15 || !(j == j)) ? long(-1e15) : long(j);
}

}  // namespace

CoarseGrainer::CoarseGrainer(const GridSpec& spec, KernelType kernel, double width, FieldOptions options)
    : grid_(spec), kernel_{kernel, width}, options_(options) {
    if (!(width > 0.0) || !std::isfinite(width))
        detail::throw_input_error("cg.width", "the kernel width must be positive and finite",
                                  "set the width in metres, e.g. half a particle diameter");
    stride_ = options_.fabric ? 19 : 12;
    particle_acc_.assign(grid_.size() * stride_, 0.0);
    contact_acc_.assign(grid_.size() * 9, 0.0);
    if (spec.system == CoordinateSystem::cartesian) line_weight_.assign(grid_.size(), 0.0);
    if (spec.system == CoordinateSystem::cartesian) {
        int smoothed = 0;
        for (int a = 0; a < 3; ++a)
            if (!grid_.spec().axes[a].averaged) {
                ++smoothed;
                resolved_axis_ = a;
            }
        if (smoothed != 1) resolved_axis_ = -1;
    }
}

void CoarseGrainer::reset() {
    std::fill(particle_acc_.begin(), particle_acc_.end(), 0.0);
    std::fill(contact_acc_.begin(), contact_acc_.end(), 0.0);
    samples_ = 0;
}

void CoarseGrainer::update_periods(const domain::Box& box) {
    const GridSpec& s = grid_.spec();
    for (int a = 0; a < 3; ++a) {
        period_[a] = 0.0;
        if (s.system == CoordinateSystem::cartesian) {
            if (box.periodic(a)) period_[a] = box.length(a);
        } else if (grid_.is_angular(a)) {
            period_[a] = 2.0 * pi;
        } else if (grid_.is_axial(a)) {
            for (int b = 0; b < 3; ++b)
                if (std::abs(s.axis[b]) > 1.0 - 1e-12 && box.periodic(b)) period_[a] = box.length(b);
            if (period_[a] > 0.0 && s.system == CoordinateSystem::helical) {
                // An axial image shifts φ by 2π L/p; the fields stay separable only if that is a
                // whole number of turns.
                const double turns = period_[a] / std::abs(s.pitch);
                if (std::abs(turns - std::round(turns)) > 1e-9 * std::max(1.0, turns))
                    detail::throw_input_error("cg.grid.pitch",
                                              "the periodic length along the screw axis is not a whole "
                                              "number of pitches",
                                              "choose a box length that is a multiple of the pitch");
            }
        }
    }
}

void CoarseGrainer::axis_weights(int a, double q, double r, WeightList& out) const {
    out.clear();
    const GridAxis& ax = grid_.spec().axes[a];
    const double P = period_[a];
    if (ax.averaged) {
        const double v = P > 0.0 ? q - P * std::floor((q - ax.lo) / P) : q;
        if (v >= ax.lo && v < ax.hi) out.push_back({0, 1.0});
        return;
    }
    const std::size_t n = ax.cells;
    const double dx = grid_.cell_width(a);
    Kernel1D k = kernel_;
    if (grid_.is_angular(a)) {
        // Arc-length smoothing: width w at radius r is w/r radians. Once the support covers the
        // whole circle the kernel is replaced by the uniform one, which conserves mass.
        if (!(r > 0.0) || kernel_.cutoff() >= pi * r) {
            for (std::size_t j = 0; j < n; ++j) out.push_back({std::uint32_t(j), dx / (2.0 * pi)});
            return;
        }
        k.width = kernel_.width / r;
    }
    const double c = k.cutoff();
    auto add_centred = [&](double qc) {
        const long j0 = std::max(0L, cell_of(qc - c, ax.lo, dx));
        const long j1 = std::min(long(n) - 1, cell_of(qc + c, ax.lo, dx));
        if (j0 > j1) return;
        double prev = k.cdf(grid_.edge(a, std::size_t(j0)) - qc);
        for (long j = j0; j <= j1; ++j) {
            const double next = k.cdf(grid_.edge(a, std::size_t(j + 1)) - qc);
            if (next != prev) out.push_back({std::uint32_t(j), next - prev});
            prev = next;
        }
    };
    if (P > 0.0) {
        const long k0 = long(std::ceil((ax.lo - c - q) / P)), k1 = long(std::floor((ax.hi + c - q) / P));
        for (long kk = k0; kk <= k1; ++kk) add_centred(q + double(kk) * P);
        if (out.size() > n) {
            // A kernel wider than the period visits cells more than once: merge by cell so the
            // deposit loop stays O(cells) per axis.
            std::vector<double> dense(n, 0.0);
            for (const Weight& x : out) dense[x.cell] += x.w;
            out.clear();
            for (std::size_t j = 0; j < n; ++j)
                if (dense[j] != 0.0) out.push_back({std::uint32_t(j), dense[j]});
        }
    } else {
        add_centred(q);
    }
    // The radius is non-negative: the part of the kernel at r < 0 is folded back by a mirror image
    // at -q, so Σ_cells weight = 1 and the mass integral is exact down to the axis.
    if (grid_.is_radial(a) && q < c) add_centred(-q);
}

void CoarseGrainer::line_weights(int a, double q, double beta, double s0, double s1, WeightList& out) const {
    out.clear();
    const GridAxis& ax = grid_.spec().axes[a];
    const double P = period_[a];
    const double dx = grid_.cell_width(a);
    const double c = kernel_.cutoff();
    const double ds = s1 - s0;
    const bool short_line = std::abs(beta) * ds < 1e-4 * kernel_.width;
    // E(e) = ∫_{s0}^{s1} F(e - qc - sβ) ds = [H(e - qc - s0β) - H(e - qc - s1β)] / β; for a branch
    // much shorter than w the difference cancels, and 2-point Gauss on F is exact to O((β ds/w)⁴).
    const double g = 0.5 / std::sqrt(3.0);
    auto E = [&](double e) {
        if (short_line) {
            const double sa = s0 + (0.5 - g) * ds, sb = s0 + (0.5 + g) * ds;
            return 0.5 * ds * (kernel_.cdf(e - sa * beta) + kernel_.cdf(e - sb * beta));
        }
        return (kernel_.cdf_integral(e - s0 * beta) - kernel_.cdf_integral(e - s1 * beta)) / beta;
    };
    auto add_centred = [&](double qc) {
        const double lo = qc + std::min(s0 * beta, s1 * beta) - c, hi = qc + std::max(s0 * beta, s1 * beta) + c;
        const long j0 = std::max(0L, cell_of(lo, ax.lo, dx));
        const long j1 = std::min(long(ax.cells) - 1, cell_of(hi, ax.lo, dx));
        if (j0 > j1) return;
        double prev = E(grid_.edge(a, std::size_t(j0)) - qc);
        for (long j = j0; j <= j1; ++j) {
            const double next = E(grid_.edge(a, std::size_t(j + 1)) - qc);
            if (next != prev) out.push_back({std::uint32_t(j), next - prev});
            prev = next;
        }
    };
    if (P > 0.0) {
        const double qmin = q + std::min(s0 * beta, s1 * beta), qmax = q + std::max(s0 * beta, s1 * beta);
        const long k0 = long(std::ceil((ax.lo - c - qmax) / P)), k1 = long(std::floor((ax.hi + c - qmin) / P));
        for (long kk = k0; kk <= k1; ++kk) add_centred(q + double(kk) * P);
    } else {
        add_centred(q);
    }
}

bool CoarseGrainer::exact_line(const Vec3& x, const Vec3& b, double& s0, double& s1) const {
    s0 = 0.0;
    s1 = 1.0;
    for (int a = 0; a < 3; ++a) {
        if (a == resolved_axis_) continue;
        const GridAxis& ax = grid_.spec().axes[a];
        if (period_[a] > 0.0) {
            if (std::abs(period_[a] - (ax.hi - ax.lo)) <= 1e-12 * period_[a]) continue;
            return false;  // averaged over part of a period: quadrature handles the images
        }
        // The branch lies inside the averaging slab lo <= x + s b < hi for s in [ta, tb].
        if (b[a] == 0.0) {
            if (x[a] < ax.lo || x[a] >= ax.hi) s1 = s0;
            continue;
        }
        double ta = (ax.lo - x[a]) / b[a], tb = (ax.hi - x[a]) / b[a];
        if (ta > tb) std::swap(ta, tb);
        s0 = std::max(s0, ta);
        s1 = std::min(s1, tb);
    }
    if (s1 < s0) s1 = s0;
    return true;
}

void CoarseGrainer::deposit(const std::array<WeightList, 3>& w, const double* values, std::size_t n,
                            std::vector<double>& acc, std::size_t stride) const {
    const std::size_t n1 = grid_.cells(1), n2 = grid_.cells(2);
    for (const Weight& a : w[0])
        for (const Weight& b : w[1]) {
            const double wab = a.w * b.w;
            const std::size_t row = (std::size_t(a.cell) * n1 + b.cell) * n2;
            for (const Weight& c : w[2]) {
                const double wabc = wab * c.w;
                double* cell = &acc[(row + c.cell) * stride];
                for (std::size_t k = 0; k < n; ++k) cell[k] += wabc * values[k];
            }
        }
}

void CoarseGrainer::count_contacts(const particles::ParticleStore& particles, std::span<const ContactSample> contacts,
                                   const domain::Box& box) {
    contact_count_.assign(particles.size(), 0.0);
    contact_fabric_.assign(particles.size() * 6, 0.0);
    auto add = [&](std::size_t i, const Vec3& n) {
        contact_count_[i] += 1.0;
        double* f = &contact_fabric_[i * 6];
        f[0] += n.x * n.x;
        f[1] += n.x * n.y;
        f[2] += n.x * n.z;
        f[3] += n.y * n.y;
        f[4] += n.y * n.z;
        f[5] += n.z * n.z;
    };
    for (const ContactSample& c : contacts) {
        const Vec3& xi = particles.position[c.i];
        const Vec3 b = c.j >= 0 ? box.minimum_image(particles.position[std::size_t(c.j)], xi)
                                : box.minimum_image(c.contact_point, xi);
        if (norm2(b) == 0.0) continue;
        const Vec3 n = normalized(b);
        add(c.i, n);
        if (c.j >= 0) add(std::size_t(c.j), n);  // n ⊗ n is even in n
    }
}

bool CoarseGrainer::point_weights(const LocalPoint& lp) {
    const bool curvilinear = grid_.spec().system != CoordinateSystem::cartesian;
    const double r = curvilinear ? lp.q[0] : 0.0;
    for (int a = 0; a < 3; ++a) {
        axis_weights(a, lp.q[a], r, scratch_[a]);
        if (scratch_[a].empty()) return false;
    }
    return true;
}

void CoarseGrainer::add_particles(const particles::ParticleStore& ps) {
    double v[19];
    for (std::size_t i = 0; i < ps.size(); ++i) {
        const LocalPoint lp = grid_.locate(ps.position[i]);
        if (!point_weights(lp)) continue;
        const double m = ps.mass[i], R = ps.radius[i];
        const double volume = 4.0 / 3.0 * pi * R * R * R;
        const Vec3 u{dot(lp.frame[0], ps.velocity[i]), dot(lp.frame[1], ps.velocity[i]),
                     dot(lp.frame[2], ps.velocity[i])};
        v[0] = 1.0;
        v[1] = volume;
        v[2] = m;
        v[3] = m * u.x;
        v[4] = m * u.y;
        v[5] = m * u.z;
        v[6] = m * u.x * u.x;
        v[7] = m * u.x * u.y;
        v[8] = m * u.x * u.z;
        v[9] = m * u.y * u.y;
        v[10] = m * u.y * u.z;
        v[11] = m * u.z * u.z;
        if (options_.fabric) {
            const double* f = &contact_fabric_[i * 6];
            const double F[3][3] = {{f[0], f[1], f[2]}, {f[1], f[3], f[4]}, {f[2], f[4], f[5]}};
            double L[3][3];  // R F Rᵀ, rows of R = local frame
            for (int p = 0; p < 3; ++p)
                for (int q = 0; q < 3; ++q) {
                    double s = 0.0;
                    for (int k = 0; k < 3; ++k)
                        for (int l = 0; l < 3; ++l) s += lp.frame[p][k] * F[k][l] * lp.frame[q][l];
                    L[p][q] = s;
                }
            v[12] = contact_count_[i];
            v[13] = volume * L[0][0];
            v[14] = volume * L[0][1];
            v[15] = volume * L[0][2];
            v[16] = volume * L[1][1];
            v[17] = volume * L[1][2];
            v[18] = volume * L[2][2];
        }
        deposit(scratch_, v, stride_, particle_acc_, stride_);
    }
}

void CoarseGrainer::add_contact(const Vec3& x, const Vec3& b, const Vec3& f) {
    double t[9];
    if (resolved_axis_ >= 0) {
        double s0 = 0.0, s1 = 1.0;
        if (exact_line(x, b, s0, s1)) {
            if (s1 <= s0) return;
            for (int a = 0; a < 3; ++a) {
                scratch_[a].clear();
                if (a != resolved_axis_) scratch_[a].push_back({0, 1.0});
            }
            line_weights(resolved_axis_, x[resolved_axis_], b[resolved_axis_], s0, s1, scratch_[resolved_axis_]);
            for (int p = 0; p < 3; ++p)
                for (int q = 0; q < 3; ++q) t[3 * p + q] = -f[p] * b[q];
            deposit(scratch_, t, 9, contact_acc_, 9);
            return;
        }
    }
    // Gauss-Legendre along the branch (Weinhart et al. 2012, contact stress). The integrand, the
    // cell-averaged kernel along the branch, varies on the kernel scale cutoff/3 (w for the
    // Gaussian); two nodes per such length keep the error near 1e-3 of the stress for the cut
    // Gaussian (its jump at 3w limits the order) and near 1e-4 for Lucy
    // (ColumnKernels.BranchQuadratureAgreesWithTheExactLineIntegral).
    const bool curvilinear = grid_.spec().system != CoordinateSystem::cartesian;
    const double len = norm(b);
    const std::size_t nq = std::min(max_quadrature, std::size_t(1 + std::ceil(2.0 * len / (kernel_.cutoff() / 3.0))));
    const GaussLegendre& gl = gauss_legendre()[nq];
    for (int p = 0; p < 3; ++p)
        for (int q = 0; q < 3; ++q) t[3 * p + q] = -f[p] * b[q];
    for (std::size_t k = 0; k < nq; ++k) {
        const LocalPoint lp = grid_.locate(x + gl.s[k] * b);
        if (!point_weights(lp)) continue;
        if (!curvilinear) {
            // Fixed frame: sum the scalar weights of all nodes first, then add the 9 components
            // once per touched cell (cost (nq + 9) instead of 9 nq per support cell).
            const std::size_t n1 = grid_.cells(1), n2 = grid_.cells(2);
            for (const Weight& a : scratch_[0])
                for (const Weight& bw : scratch_[1])
                    for (const Weight& c : scratch_[2]) {
                        const std::size_t cell = (std::size_t(a.cell) * n1 + bw.cell) * n2 + c.cell;
                        if (line_weight_[cell] == 0.0) touched_.push_back(std::uint32_t(cell));
                        line_weight_[cell] += gl.w[k] * a.w * bw.w * c.w;
                    }
            continue;
        }
        const Vec3 fl{dot(lp.frame[0], f), dot(lp.frame[1], f), dot(lp.frame[2], f)};
        const Vec3 bl{dot(lp.frame[0], b), dot(lp.frame[1], b), dot(lp.frame[2], b)};
        double tl[9];
        for (int p = 0; p < 3; ++p)
            for (int q = 0; q < 3; ++q) tl[3 * p + q] = -gl.w[k] * fl[p] * bl[q];
        deposit(scratch_, tl, 9, contact_acc_, 9);
    }
    for (std::uint32_t cell : touched_) {
        double* acc = &contact_acc_[std::size_t(cell) * 9];
        const double w = line_weight_[cell];
        for (int k = 0; k < 9; ++k) acc[k] += w * t[k];
        line_weight_[cell] = 0.0;
    }
    touched_.clear();
}

void CoarseGrainer::accumulate(const particles::ParticleStore& particles, std::span<const ContactSample> contacts,
                               const domain::Box& box) {
    update_periods(box);
    const std::size_t n = particles.size();
    for (const ContactSample& c : contacts)
        if (c.i >= n || c.j >= std::int64_t(n))
            throw std::out_of_range("cg: contact sample refers to a particle slot beyond the store");
    if (options_.fabric) count_contacts(particles, contacts, box);
    add_particles(particles);
    for (const ContactSample& c : contacts) {
        const Vec3& xi = particles.position[c.i];
        const Vec3 b = c.j >= 0 ? box.minimum_image(particles.position[std::size_t(c.j)], xi)
                                : box.minimum_image(c.contact_point, xi);
        add_contact(xi, b, c.force_on_i);
    }
    ++samples_;
}

}  // namespace screwdem::cg
