#include "screwdem/neighbour/verlet_neighbours.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>
#include <string>
#include <unordered_map>
#include <utility>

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

/// Merges extra (row, partner) pairs, none already in `list`, into its ascending rows.
void merge_pairs(NeighbourList& list, std::vector<std::pair<std::uint32_t, std::uint32_t>>& extra) {
    if (extra.empty()) return;
    std::sort(extra.begin(), extra.end());
    const std::size_t n = list.offset.size() - 1;
    std::vector<std::uint32_t> offset(n + 1, 0), partner;
    partner.reserve(list.partner.size() + extra.size());
    std::size_t e = 0;
    for (std::size_t i = 0; i < n; ++i) {
        auto p = list.partner.begin() + list.offset[i], pe = list.partner.begin() + list.offset[i + 1];
        // Both runs ascending and disjoint: a plain merge keeps the row ascending.
        while (p != pe || (e < extra.size() && extra[e].first == i)) {
            if (e < extra.size() && extra[e].first == i && (p == pe || extra[e].second < *p)) partner.push_back(extra[e++].second);
            else partner.push_back(*p++);
        }
        offset[i + 1] = static_cast<std::uint32_t>(partner.size());
    }
    list.offset.swap(offset);
    list.partner.swap(partner);
}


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
            const double mid = lo <= hi ? 0.5 * (lo + hi) : (hi < box_.lo[a] ? box_.lo[a] : (lo > box_.hi[a] ? box_.hi[a] : box_.lo[a]));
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

bool VerletNeighbours::renew_movers(const particles::ParticleStore& store, NeighbourList& list) {
    // Partial rebuild. When e1 + e2 > 0 because a few particles used up their allowance, only the
    // particles with e_i > θ = -skin/4 are renewed: reference = now,
    // allowance from the speed now, pairs found against every other particle's reference (the
    // build's criterion, so the list is what a build at the reference positions gives: restarts
    // stay exact). Afterwards every e_i ≤ θ < 0 and the renewed e_i ≤ -skin/2, so e1 + e2 < 0 and
    // the criterion holds again. More than max(16, N/64) particles at once (each costs O(N)) or
    // walls relying on the skin: false, a full build.
    const std::size_t n = store.size();
    if (!built_ || track_wall_margin_ || n != reference_position_.size() || list.offset.size() != n + 1) return false;
    const double half = 0.5 * skin_;
    const std::size_t most = std::max<std::size_t>(16, n / 64);
    // The threshold θ = -skin/4 leaves room before the next renewal (θ = 0, the least that
    // restores the criterion, renewed at nearly every step on the screw benchmark: a build is
    // cheaper then).
    std::vector<double> excess(n);
    std::size_t above_early = 0;
    for (std::size_t i = 0; i < n; ++i) {
        const Vec3 d = box_.minimum_image(store.position[i], reference_position_[i]);
        const double e = std::sqrt(d.x * d.x + d.y * d.y + d.z * d.z) - allowance_[i];
        if (!std::isfinite(e)) return false;
        excess[i] = e;
        above_early += e > -0.5 * half;
    }
    const double theta = -0.5 * half;
    if (above_early > most) return false;
    std::vector<std::uint32_t> renew;
    for (std::size_t i = 0; i < n; ++i)
        if (excess[i] > theta) renew.push_back(static_cast<std::uint32_t>(i));
    if (renew.empty()) return true;
    std::vector<char> renewed(n, 0);
    for (const std::uint32_t i : renew) {
        renewed[i] = 1;
        reference_position_[i] = box_.wrap(store.position[i]);
        allowance_[i] = allowance_of_speed(norm(store.velocity[i]));
    }
    // The rows without the renewed particles' pairs, then their new pairs merged in.
    std::size_t kept = 0;
    std::vector<std::uint32_t> offset(n + 1, 0);
    for (std::size_t i = 0; i < n; ++i) {
        const std::uint32_t b = list.offset[i], e = list.offset[i + 1];
        if (!renewed[i])
            for (std::uint32_t k = b; k < e; ++k)
                if (!renewed[list.partner[k]]) list.partner[kept++] = list.partner[k];
        offset[i + 1] = static_cast<std::uint32_t>(kept);
    }
    list.partner.resize(kept);
    list.offset.swap(offset);
    std::vector<std::pair<std::uint32_t, std::uint32_t>> extra;
    for (const std::uint32_t k : renew) {
        const double rk = store.radius[k] + allowance_[k];
        const Vec3 xk = reference_position_[k];
        for (std::size_t j = 0; j < n; ++j) {
            if (j == k || (renewed[j] && j < k)) continue;
            const Vec3 d = box_.minimum_image(reference_position_[j], xk);
            const double rc = rk + (store.radius[j] + allowance_[j]);
            if (d.x * d.x + d.y * d.y + d.z * d.z < rc * rc)
                extra.emplace_back(std::min<std::uint32_t>(k, static_cast<std::uint32_t>(j)),
                                   std::max<std::uint32_t>(k, static_cast<std::uint32_t>(j)));
        }
    }
    merge_pairs(list, extra);
    movers_.clear();
    for (std::size_t i = 0; i < n; ++i)
        if (allowance_[i] > half) movers_.push_back(static_cast<std::uint32_t>(i));
    ++renew_count_;
    renewed_particles_ += renew.size();
    return true;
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
    movers_.clear();
    max_allowance_ = 0.5 * skin_;
    for (std::size_t i = 0; i < n; ++i) {
        max_allowance_ = std::max(max_allowance_, allowance_[i]);
        if (allowance_[i] > 0.5 * skin_) movers_.push_back(static_cast<std::uint32_t>(i));
    }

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

void VerletNeighbours::add_mover_pairs(const particles::ParticleStore& store, NeighbourList& list) const {
    // Each mover m scans the cells within (R_m + a_m) + max_j (R_j + a_j) of it (no periodic axes:
    // kinematic skins are off there). Cell coordinates are clamped and monotone, so every partner
    // within that distance lies in the scanned range. A pair of two movers is taken by the mover
    // of the smaller slot.
    const double half = 0.5 * skin_;
    double reach_other = 0.0;
    for (const Sphere& q : sorted_) reach_other = std::max(reach_other, q.r);
    const int nx = grid_.counts()[0], ny = grid_.counts()[1];
    std::vector<std::pair<std::uint32_t, std::uint32_t>> extra;
    for (const std::uint32_t m : movers_) {
        const Vec3 w = store.position[m];
        const double rm = store.radius[m] + allowance_[m];
        const double reach = rm + reach_other;
        int lo[3], hi[3];
        for (int a = 0; a < 3; ++a) {
            lo[a] = grid_.coordinate(a, w[a] - reach);
            hi[a] = grid_.coordinate(a, w[a] + reach);
        }
        for (int cz = lo[2]; cz <= hi[2]; ++cz)
            for (int cy = lo[1]; cy <= hi[1]; ++cy) {
                const std::size_t base = (static_cast<std::size_t>(cz) * ny + cy) * nx;
                const std::uint32_t k1 = cell_start_[base + hi[0] + 1];
                for (std::uint32_t k = cell_start_[base + lo[0]]; k < k1; ++k) {
                    const std::uint32_t j = sorted_slot_[k];
                    if (j == m || (j < m && allowance_[j] > half)) continue;
                    const Sphere& q = sorted_[k];
                    const double dx = q.x - w.x, dy = q.y - w.y, dz = q.z - w.z;
                    const double rc = rm + q.r;
                    if (dx * dx + dy * dy + dz * dz < rc * rc) extra.emplace_back(std::min(m, j), std::max(m, j));
                }
            }
    }
    merge_pairs(list, extra);
}

bool VerletNeighbours::follow_slots(const particles::ParticleStore& store, NeighbourList& list) {
    if (!built_) return false;
    const std::size_t n = store.size(), n0 = reference_id_.size();
    if (list.offset.size() != n0 + 1) return false;
    std::unordered_map<std::uint64_t, std::uint32_t> old_slot;
    old_slot.reserve(n0);
    for (std::size_t s = 0; s < n0; ++s) old_slot.emplace(reference_id_[s], static_cast<std::uint32_t>(s));
    constexpr std::uint32_t none = UINT32_MAX;
    std::vector<std::uint32_t> new_of_old(n0, none), appended;
    std::vector<Vec3> position(n);
    std::vector<double> allowance(n, 0.5 * skin_);
    for (std::size_t s = 0; s < n; ++s) {
        const auto it = old_slot.find(store.id[s]);
        if (it == old_slot.end()) {
            // Appended particles cost O(N) each (below); many at once are cheaper in a build.
            if (appended.size() >= 64 || !(store.radius[s] <= max_radius_)) return false;
            appended.push_back(static_cast<std::uint32_t>(s));
            position[s] = box_.wrap(store.position[s]);
        } else {
            new_of_old[it->second] = static_cast<std::uint32_t>(s);
            position[s] = reference_position_[it->second];
            allowance[s] = allowance_[it->second];
        }
    }
    std::vector<std::pair<std::uint32_t, std::uint32_t>> pairs;
    pairs.reserve(list.partner.size() + 16 * appended.size());
    for (std::size_t a = 0; a < n0; ++a) {
        const std::uint32_t na = new_of_old[a];
        if (na == none) continue;
        for (std::uint32_t k = list.offset[a]; k < list.offset[a + 1]; ++k) {
            const std::uint32_t nb = new_of_old[list.partner[k]];
            if (nb != none) pairs.emplace_back(std::min(na, nb), std::max(na, nb));
        }
    }
    // An appended particle pairs with every particle within (R_k + a_k) + (R_j + a_j) of it, all
    // at their build positions (its own: now): the build's criterion, so the list stays what a
    // build at the reference positions gives, and the displacement criterion covers the new pairs.
    std::vector<char> is_new(n, 0);
    for (const std::uint32_t k : appended) is_new[k] = 1;
    for (const std::uint32_t k : appended) {
        const double rk = store.radius[k] + allowance[k];
        for (std::size_t j = 0; j < n; ++j) {
            if (j == k || (is_new[j] && j < k)) continue;
            const Vec3 d = box_.minimum_image(position[j], position[k]);
            const double rc = rk + (store.radius[j] + allowance[j]);
            if (d.x * d.x + d.y * d.y + d.z * d.z < rc * rc)
                pairs.emplace_back(std::min<std::uint32_t>(k, static_cast<std::uint32_t>(j)),
                                   std::max<std::uint32_t>(k, static_cast<std::uint32_t>(j)));
        }
    }
    // Rows by counting, then each (short) row sorted: O(P), not a sort of all P pairs.
    list.offset.assign(n + 1, 0);
    for (const auto& pr : pairs) ++list.offset[pr.first + 1];
    for (std::size_t i = 0; i < n; ++i) list.offset[i + 1] += list.offset[i];
    list.partner.resize(pairs.size());
    {
        std::vector<std::uint32_t> cursor(list.offset.begin(), list.offset.end() - 1);
        for (const auto& pr : pairs) list.partner[cursor[pr.first]++] = pr.second;
    }
    for (std::size_t i = 0; i < n; ++i)
        std::sort(list.partner.begin() + list.offset[i], list.partner.begin() + list.offset[i + 1]);

    reference_position_.swap(position);
    reference_id_ = store.id;
    allowance_.swap(allowance);
    movers_.clear();
    max_allowance_ = 0.5 * skin_;
    for (std::size_t i = 0; i < n; ++i) {
        max_allowance_ = std::max(max_allowance_, allowance_[i]);
        if (allowance_[i] > 0.5 * skin_) movers_.push_back(static_cast<std::uint32_t>(i));
    }
    ++follow_count_;
    return true;
}

VerletNeighbours::Top VerletNeighbours::excesses(const particles::ParticleStore& store) const {
    const DisplacementBound d = displacements(store);
    const double half = 0.5 * skin_;
    if (movers_.empty()) return {d.largest - half, d.second - half, d.largest};
    // Per-particle allowances: e_i = δ_i - a_i (NaN: infinite, a rebuild).
    const std::size_t n = std::min(store.size(), reference_position_.size());
    double e1 = -std::numeric_limits<double>::infinity(), e2 = e1;
    for (std::size_t s = 0; s < n; ++s) {
        const Vec3 x = box_.minimum_image(store.position[s], reference_position_[s]);
        double e = std::sqrt(x.x * x.x + x.y * x.y + x.z * x.z) - allowance_[s];
        if (!(e == e)) e = std::numeric_limits<double>::infinity();
        if (e > e2) {
            if (e > e1) {
                e2 = e1;
                e1 = e;
            } else {
                e2 = e;
            }
        }
    }
    if (n < 2) e2 = -half;
    return {e1, e2, d.largest};
}

bool VerletNeighbours::needs_rebuild(const particles::ParticleStore& store, double wall_displacement) const {
    if (!built_ || store.size() != reference_position_.size()) return true;
    const Top t = excesses(store);
    if (t.e1 + std::max(t.e2, wall_displacement - 0.5 * skin_) > 0.0) return true;
    return track_wall_margin_ && t.d1 > skin_;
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
    const int threads = n >= core::parallel_min_integration_particles ? omp_get_max_threads() : 1;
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
    // The cells of the whole box: a sort is rare (every sort_every steps), and the order is then
    // the same as with a box-wide grid, whatever the particles' extent.
    sort_grid_.sort(store.position, cell_of, cell_start, order);
    return order;
}

}  // namespace screwdem::neighbour
