// The Verlet list's grid and its full build (rows in parallel, movers after them), the
// allowances of the kinematic skins and the sort order by cell. Partial updates are in
// verlet_partial_updates.cpp, the rebuild criterion in verlet_rebuild_criterion.cpp.
#include "screwdem/neighbour/verlet_neighbours.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "screwdem/core/error.hpp"
#include "screwdem/core/parallel_thresholds.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::neighbour {

namespace {

// Cells of half the cut-off with a 5^3 stencil scan 15.6 r_c^3 instead of 27 r_c^3 around each
// particle; measured 20% faster than 3^3 cells of one cut-off on the box benchmark (see report).
constexpr int stencil_reach = 2;

// Below this many particles a second thread costs more than it saves.
constexpr std::size_t parallel_threshold = core::parallel_min_list_particles;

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
            fail("domain.box",
                 "the box has non-positive length " + std::to_string(box_.length(a)) + " m on axis " + std::to_string(a),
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
    sort_grid_ = grid_;
}

CellGrid VerletNeighbours::grid_for(std::span<const Vec3> position) const {
    // On walls/open axes the cells cover the particles' bounding box (within the box), not the
    // box: a hopper feeder's ~2000 beads occupy a fraction of its domain, and the counting sort
    // and the cell offsets are O(cells). Particles outside the box still clamp into the boundary
    // cells (exact, see CellGrid). Periodic axes keep the whole period (the images need it). The
    // grid is a function of the current positions only, so a restart that repeats a build gets
    // the same cells (and the same sort order).
    domain::Box region = box_;
    const double min_length = cutoff();
    for (int a = 0; a < 3; ++a) {
        if (box_.periodic(a)) continue;
        double lo = std::numeric_limits<double>::infinity(), hi = -lo;
        for (const Vec3& x : position)
            if (std::isfinite(x[a])) {
                lo = x[a] < lo ? x[a] : lo;
                hi = x[a] > hi ? x[a] : hi;
            }
        lo = std::max(lo, box_.lo[a]);
        hi = std::min(hi, box_.hi[a]);
        if (!(hi - lo >= min_length)) {  // also: no finite position, or all outside on one side
            const double mid = lo <= hi ? 0.5 * (lo + hi)
                                        : (hi < box_.lo[a] ? box_.lo[a] : (lo > box_.hi[a] ? box_.hi[a] : box_.lo[a]));
            lo = mid - 0.5 * min_length;
            hi = mid + 0.5 * min_length;
        }
        region.lo[a] = lo;
        region.hi[a] = hi;
    }
    return CellGrid(region, cutoff(), stencil_reach);
}

void VerletNeighbours::choose_allowances(const particles::ParticleStore& store) {
    const std::size_t n = store.size();
    const double half = 0.5 * skin_;
    allowance_.assign(n, half);
    if (!kinematic_skins_ || box_.any_periodic() || n < 8) return;
    // Kinematic skins: the list is rebuilt when the particles' displacements use up their
    // allowances, at about T0 = (skin/2) / v_ref for the bulk, v_ref the 80th percentile of the
    // speeds. A particle faster than that would force rebuilds sooner; it gets a_i = 1.25 |v_i| T0
    // instead (1.25: room for speeding up within T0), so that it lasts as long as the bulk, capped
    // at R_max so that its wider search stays local. Below 1.5 skin/2 it keeps skin/2 (no gain
    // worth its wider search). A function of the build's velocities alone: exact reruns.
    std::vector<double> speed(n);
    for (std::size_t i = 0; i < n; ++i) speed[i] = norm(store.velocity[i]);
    std::vector<double> sorted = speed;
    const std::size_t q = (8 * n) / 10;
    std::nth_element(sorted.begin(), sorted.begin() + static_cast<std::ptrdiff_t>(q), sorted.end());
    reference_speed_ = sorted[q];
    for (std::size_t i = 0; i < n; ++i) allowance_[i] = allowance_of_speed(speed[i]);
}

double VerletNeighbours::allowance_of_speed(double speed) const {
    const double half = 0.5 * skin_;
    if (!kinematic_skins_ || box_.any_periodic() || !(speed > 0.0)) return half;  // also NaN
    const double cap = std::max(half, max_radius_);
    const double a = reference_speed_ > 0.0 ? 1.25 * speed * (half / reference_speed_) : cap;
    return a > 1.5 * half ? std::min(a, cap) : half;
}

void VerletNeighbours::build(const particles::ParticleStore& store, NeighbourList& list,
                             std::span<const double> allowance) {
    const std::size_t n = store.size();
    double r_max = 0.0;
    for (double r : store.radius) r_max = std::max(r_max, r);
    if (r_max > max_radius_) {  // a larger particle than announced: regrow cells, stay exact
        max_radius_ = r_max;
        make_grid();
    }
    if (allowance.size() == n) allowance_.assign(allowance.begin(), allowance.end());
    else choose_allowances(store);
    collect_movers();

    grid_ = grid_for(store.position);
    grid_.sort(store.position, cell_of_, cell_start_, sorted_slot_);
    sorted_.resize(n);
    for (std::size_t k = 0; k < n; ++k) {
        const std::uint32_t s = sorted_slot_[k];
        const Vec3 w = grid_.wrap(store.position[s]);
        sorted_[k] = {w.x, w.y, w.z, store.radius[s] + allowance_[s]};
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
    if (!movers_.empty()) add_mover_pairs(store, list);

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
    const double half = 0.5 * skin_;
    const bool movers = !movers_.empty();
    partners.clear();
    partners.reserve((last - first) * 8);
    for (std::size_t i = first; i < last; ++i) {
        // A mover's pairs all come from its own, wider search (add_mover_pairs).
        if (movers && allowance_[i] > half) {
            row_size[i] = 0;
            continue;
        }
        const Vec3 w = grid_.wrap(store.position[i]);
        const double ri = store.radius[i] + allowance_[i];
        const std::uint32_t c = cell_of_[i];
        const int cx = static_cast<int>(c % nx), cy = static_cast<int>((c / nx) % ny), cz = static_cast<int>(c / nx / ny);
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
                        if (movers && allowance_[j] > half) continue;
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

std::vector<std::uint32_t> VerletNeighbours::cell_order(const particles::ParticleStore& store) const {
    std::vector<std::uint32_t> cell_of, cell_start, order;
    // The cells of the whole box: a sort is rare (every sort_every steps), and the order is then
    // the same as with a box-wide grid, whatever the particles' extent.
    sort_grid_.sort(store.position, cell_of, cell_start, order);
    return order;
}

}  // namespace screwdem::neighbour
