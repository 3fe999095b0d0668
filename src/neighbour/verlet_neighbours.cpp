#include "screwdem/neighbour/verlet_neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>

#include "screwdem/core/error.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::neighbour {

namespace {

// Cells of half the cut-off with a 5^3 stencil scan 15.6 r_c^3 instead of 27 r_c^3 around each
// particle; measured 20% faster than 3^3 cells of one cut-off on the box benchmark (see report).
constexpr int stencil_reach = 2;

// Below this many particles a second thread costs more than it saves.
constexpr std::size_t parallel_threshold = 4096;

[[noreturn]] void fail(const std::string& key, const std::string& what, const std::string& fix) {
    throw InputError(SourceLocation{}, key, what, fix);
}

}  // namespace

VerletNeighbours::VerletNeighbours(const domain::Box& box, double skin, double max_radius)
    : box_(box), skin_(skin), max_radius_(max_radius) {
    if (!(skin > 0.0) || !std::isfinite(skin))
        fail("neighbour.skin", "the Verlet skin must be a positive length, got " + std::to_string(skin),
             "use a skin of about 0.1 particle diameters");
    if (!(max_radius > 0.0) || !std::isfinite(max_radius))
        fail("particles.radius", "the largest particle radius must be positive, got " + std::to_string(max_radius),
             "give every particle species a positive radius");
    make_grid();
}

void VerletNeighbours::set_box(const domain::Box& box) {
    box_ = box;
    make_grid();
    built_ = false;
}

void VerletNeighbours::make_grid() {
    const double rc = cutoff();
    for (int a = 0; a < 3; ++a) {
        if (!(box_.length(a) > 0.0))
            fail("domain.box", "the box has non-positive length " + std::to_string(box_.length(a)) + " m on axis " +
                                   std::to_string(a),
                 "make hi greater than lo on every axis");
        // With L < 2 r_c two images of one partner can both be within range (or a particle with
        // its own image); a half list with one minimum-image separation per pair cannot hold that.
        if (box_.periodic(a) && box_.length(a) < 2.0 * rc)
            fail("domain.box",
                 "periodic axis " + std::to_string(a) + " is " + std::to_string(box_.length(a)) +
                     " m long, shorter than two neighbour cut-offs 2 (2 R_max + skin) = " + std::to_string(2.0 * rc) +
                     " m",
                 "lengthen the periodic axis or use smaller particles / skin");
    }
    grid_ = CellGrid(box_, rc, stencil_reach);
}

void VerletNeighbours::build(const particles::ParticleStore& store, NeighbourList& list) {
    const std::size_t n = store.size();
    double r_max = 0.0;
    for (double r : store.radius) r_max = std::max(r_max, r);
    if (r_max > max_radius_) {  // a larger particle than announced: regrow cells, stay exact
        max_radius_ = r_max;
        make_grid();
    }

    grid_.sort(store.position, cell_of_, cell_start_, sorted_slot_);
    sorted_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t s = sorted_slot_[k];
        const Vec3 w = grid_.wrap(store.position[s]);
        sorted_[k] = {w.x, w.y, w.z, store.radius[s]};
    }

    list.offset.assign(n + 1, 0);
    int threads = 1;
#ifdef SCREWDEM_HAVE_OPENMP
    if (n >= parallel_threshold) threads = omp_get_max_threads();
#endif
    thread_partners_.resize(static_cast<std::size_t>(threads));
    // Rows are independent and concatenated in slot order, so the list is the same for any
    // number of threads.
#ifdef SCREWDEM_HAVE_OPENMP
#pragma omp parallel num_threads(threads)
#endif
    {
        int t = 0;
#ifdef SCREWDEM_HAVE_OPENMP
        t = omp_get_thread_num();
#endif
        const std::size_t first = n * t / threads, last = n * (t + 1) / threads;
        build_rows(store, first, last, thread_partners_[t], list.offset.data() + 1);
    }
    for (std::size_t i = 0; i < n; ++i) list.offset[i + 1] += list.offset[i];  // row sizes -> offsets
    list.partner.resize(list.offset[n]);
    for (int t = 0; t < threads; ++t) {
        const std::size_t first = n * t / threads;
        std::copy(thread_partners_[t].begin(), thread_partners_[t].end(), list.partner.begin() + list.offset[first]);
    }

    reference_position_ = store.position;
    reference_id_ = store.id;
    built_ = true;
    ++build_count_;
}

void VerletNeighbours::build_rows(const particles::ParticleStore& store, std::size_t first, std::size_t last,
                                  std::vector<std::uint32_t>& partners, std::uint32_t* row_size) const {
    const int nx = grid_.counts()[0], ny = grid_.counts()[1];
    const std::uint32_t* start = cell_start_.data();
    const std::uint32_t* slot = sorted_slot_.data();
    const Sphere* sphere = sorted_.data();
    partners.clear();
    partners.reserve((last - first) * 8);
    for (std::size_t i = first; i < last; ++i) {
        const Vec3 w = grid_.wrap(store.position[i]);
        const double ri = store.radius[i] + skin_;
        const std::uint32_t c = cell_of_[i];
        const int cx = static_cast<int>(c % nx), cy = static_cast<int>((c / nx) % ny),
                  cz = static_cast<int>(c / nx / ny);
        const CellSegments& xs = grid_.x_segments(cx);
        const std::size_t row_begin = partners.size();
        const int m = grid_.reach();
        for (int oz = -m; oz <= m; ++oz) {
            const AxisNeighbour& nz = grid_.neighbour(2, cz, oz);
            if (nz.cell < 0) continue;
            for (int oy = -m; oy <= m; ++oy) {
                const AxisNeighbour& nyb = grid_.neighbour(1, cy, oy);
                if (nyb.cell < 0) continue;
                const std::size_t base = (static_cast<std::size_t>(nz.cell) * ny + nyb.cell) * nx;
                // Shift particle i by minus the image shift instead of shifting every partner.
                const double qy = w.y - nyb.shift, qz = w.z - nz.shift;
                for (int g = 0; g < xs.count; ++g) {
                    const CellSegment& seg = xs.segment[g];
                    const double qx = w.x - seg.shift;
                    const std::uint32_t k1 = start[base + seg.end];
                    for (std::uint32_t k = start[base + seg.begin]; k < k1; ++k) {
                        const std::uint32_t j = slot[k];
                        if (j <= i) continue;  // each pair once, under the smaller slot
                        const double dx = sphere[k].x - qx, dy = sphere[k].y - qy, dz = sphere[k].z - qz;
                        const double rc = ri + sphere[k].r;
                        if (dx * dx + dy * dy + dz * dz < rc * rc) partners.push_back(j);
                    }
                }
            }
        }
        // Ascending partners: a canonical order, and forward memory access in the pair loop.
        std::sort(partners.begin() + static_cast<std::ptrdiff_t>(row_begin), partners.end());
        row_size[i] = static_cast<std::uint32_t>(partners.size() - row_begin);
    }
}

bool VerletNeighbours::needs_rebuild(const particles::ParticleStore& store, double wall_displacement) const {
    if (!built_ || store.size() != reference_position_.size()) return true;
    const DisplacementBound d = displacements(store);
    return d.largest + std::max(d.second, wall_displacement) > skin_;
}

DisplacementBound VerletNeighbours::displacements(const particles::ParticleStore& store) const {
    const std::size_t n = std::min(store.size(), reference_position_.size());
    double L[3], half[3];
    for (int a = 0; a < 3; ++a) {
        L[a] = box_.length(a);
        // Non-periodic axes never wrap; positions wrapped by the integrator jump by exactly ±L.
        half[a] = box_.periodic(a) ? 0.5 * L[a] : std::numeric_limits<double>::infinity();
    }
    const auto image = [](double d, double length, double h) {
        if (d > h) return d - length;
        if (d < -h) return d + length;
        return d;
    };
    const Vec3* x = store.position.data();
    const Vec3* x0 = reference_position_.data();
    // The two largest squared displacements of [b, e); NaN makes both infinite (rebuild, then the
    // health check names the particle).
    const auto top_two = [&](std::size_t b, std::size_t e) {
        double m1 = 0.0, m2 = 0.0;
        bool finite = true;
        for (std::size_t s = b; s < e; ++s) {
            const double dx = image(x[s].x - x0[s].x, L[0], half[0]);
            const double dy = image(x[s].y - x0[s].y, L[1], half[1]);
            const double dz = image(x[s].z - x0[s].z, L[2], half[2]);
            const double d2 = dx * dx + dy * dy + dz * dz;
            finite &= d2 == d2;
            if (d2 > m2) {
                if (d2 > m1) {
                    m2 = m1;
                    m1 = d2;
                } else {
                    m2 = d2;
                }
            }
        }
        if (!finite) m1 = m2 = std::numeric_limits<double>::infinity();
        return std::array<double, 2>{m1, m2};
    };
    std::array<double, 2> m{0.0, 0.0};
#ifdef SCREWDEM_HAVE_OPENMP
    const int threads = n >= 8192 ? omp_get_max_threads() : 1;
    if (threads > 1) {
        std::vector<std::array<double, 2>> part(threads, {0.0, 0.0});
#pragma omp parallel num_threads(threads)
        {
            const std::size_t nt = static_cast<std::size_t>(omp_get_num_threads());
            const std::size_t me = static_cast<std::size_t>(omp_get_thread_num());
            part[me] = top_two(n * me / nt, n * (me + 1) / nt);
        }
        // Merging maxima does not depend on the order: the result is the same for any thread count.
        for (const auto& p : part)
            for (double d2 : p) {
                if (d2 > m[1]) {
                    if (d2 > m[0]) {
                        m[1] = m[0];
                        m[0] = d2;
                    } else {
                        m[1] = d2;
                    }
                }
            }
        return {std::sqrt(m[0]), std::sqrt(m[1])};
    }
#endif
    m = top_two(0, n);
    return {std::sqrt(m[0]), std::sqrt(m[1])};
}

std::vector<std::uint32_t> VerletNeighbours::cell_order(const particles::ParticleStore& store) const {
    std::vector<std::uint32_t> cell_of, cell_start, order;
    grid_.sort(store.position, cell_of, cell_start, order);
    return order;
}

}  // namespace screwdem::neighbour
