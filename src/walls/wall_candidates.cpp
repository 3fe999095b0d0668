#include "screwdem/walls/wall_candidates.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "screwdem/core/parallel_thresholds.hpp"
#include "screwdem/walls/mesh_wall.hpp"
#include "screwdem/walls/triangle_grid.hpp"

#ifdef SCREWDEM_HAVE_OPENMP
#include <omp.h>
#endif

namespace screwdem::walls {

namespace {

// Spare room per row: a refreshed row that grows by a few triangles is rewritten in place.
constexpr std::uint32_t row_slack = 4;

// Rows are refreshed in parallel from this many particles on (below, a fork/join costs more).
constexpr std::size_t parallel_min_rows = core::parallel_min_mesh_rows;

/// Per-thread scratch: the last row that saw each triangle (tags increase monotonically, so one
/// array serves every mesh without clearing).
struct Stamps {
    std::vector<std::uint32_t> seen;
    std::uint32_t tag = 0;
    std::uint32_t next(std::size_t triangles) {
        if (seen.size() < triangles) seen.resize(triangles, 0);
        if (++tag == 0) {  // wrapped: old tags could collide
            std::fill(seen.begin(), seen.end(), 0);
            tag = 1;
        }
        return tag;
    }
};

Stamps& stamps() {
    thread_local Stamps s;
    return s;
}

/// Distance from x to the axis-aligned box [lo, hi] (0 inside) [m].
double distance_to_box(const Vec3& x, const Vec3& lo, const Vec3& hi) {
    double d2 = 0.0;
    for (int a = 0; a < 3; ++a) {
        const double e = x[a] < lo[a] ? lo[a] - x[a] : (x[a] > hi[a] ? x[a] - hi[a] : 0.0);
        d2 += e * e;
    }
    return std::sqrt(d2);
}

/// Appends to `out` the triangles within radius + skin of the body-frame centre xb (ascending) and
/// returns the row's allowance (see the header).
double build_row(const MeshWall& mesh, const TriangleGrid& grid, const Vec3& xb, double radius, double skin,
                 std::vector<std::uint32_t>& out) {
    if (!is_finite(xb)) return skin;  // no row; the health check names the particle
    const auto& geo = mesh.geometry();
    const double reach = radius + skin;
    const double h = grid.cell;
    int lo[3], hi[3];
    bool outside = false;
    for (int d = 0; d < 3; ++d) {
        const double a = (xb[d] - reach - grid.origin[d]) / h, b = (xb[d] + reach - grid.origin[d]) / h;
        if (b < 0.0 || a >= grid.n[d]) outside = true;
        lo[d] = a <= 0.0 ? 0 : (a >= grid.n[d] ? grid.n[d] - 1 : static_cast<int>(a));
        hi[d] = b <= 0.0 ? 0 : (b >= grid.n[d] ? grid.n[d] - 1 : static_cast<int>(b));
    }
    const std::size_t first = out.size();
    if (!outside) {
        const double reach2 = reach * reach;
        Stamps& st = stamps();
        const std::uint32_t tag = st.next(geo.size());
        std::uint32_t* seen = st.seen.data();
        for (int k = lo[2]; k <= hi[2]; ++k)
            for (int j = lo[1]; j <= hi[1]; ++j)
                for (int i = lo[0]; i <= hi[0]; ++i) {
                    const std::size_t c = grid.index(i, j, k);
                    for (std::uint32_t m = grid.offset[c]; m < grid.offset[c + 1]; ++m) {
                        const std::uint32_t t = grid.item[m];
                        if (seen[t] == tag) continue;
                        seen[t] = tag;
                        if (norm2(closest_point(geo[t], xb).point - xb) < reach2) out.push_back(t);
                    }
                }
        std::sort(out.begin() + static_cast<std::ptrdiff_t>(first), out.end());
    }
    if (out.size() > first) return skin;
    // Empty row: every triangle lies in the body-frame bounding box, at least this far away.
    return std::max(skin, distance_to_box(xb, mesh.box_lo(), mesh.box_hi()) - radius);
}

/// Rows built for a range of slots, before they are written into the pool.
struct NewRows {
    std::vector<std::uint32_t> slot, end, triangle;
    std::vector<Vec3> reference;
    std::vector<double> allowance;
    void clear() {
        slot.clear();
        end.clear();
        triangle.clear();
        reference.clear();
        allowance.clear();
    }
};

}  // namespace

void WallCandidates::build(MeshWall& mesh, const TriangleGrid& grid, const std::vector<Vec3>& position,
                           const std::vector<double>& radius, double skin) {
    std::vector<Vec3> xb(position.size());
    for (std::size_t p = 0; p < position.size(); ++p) xb[p] = mesh.pose().to_body(position[p]);
    restore(mesh, grid, xb, radius, skin);
    mesh.mark_build();
}

void WallCandidates::restore(const MeshWall& mesh, const TriangleGrid& grid, const std::vector<Vec3>& ref,
                             const std::vector<double>& radius, double skin) {
    const std::size_t n = ref.size();
    begin.assign(n, 0);
    count.assign(n, 0);
    capacity.assign(n, 0);
    reference = ref;
    allowance.assign(n, skin);
    triangle.clear();
    for (std::size_t p = 0; p < n; ++p) {
        begin[p] = static_cast<std::uint32_t>(triangle.size());
        if (!std::isnan(ref[p].x)) allowance[p] = build_row(mesh, grid, ref[p], radius[p], skin, triangle);
        count[p] = static_cast<std::uint32_t>(triangle.size()) - begin[p];
        capacity[p] = count[p] + row_slack;
        triangle.resize(triangle.size() + row_slack);
    }
    pairs = 0;
    for (std::uint32_t c : count) pairs += c;
    rows_built += n;
}

std::size_t WallCandidates::refresh(const MeshWall& mesh, const TriangleGrid& grid, std::span<const Vec3> position,
                                    std::span<const double> radius, double skin, int threads) {
    const std::size_t n = position.size();
    if (count.size() != n) {  // slots changed without follow_slots(): nothing to keep
        begin.assign(n, 0);
        count.assign(n, 0);
        capacity.assign(n, 0);
        reference.assign(n, Vec3{std::numeric_limits<double>::quiet_NaN(), 0, 0});
        allowance.assign(n, skin);
        triangle.clear();
        pairs = 0;
    }
    const RigidPose& pose = mesh.pose();
    if (n < parallel_min_rows) threads = 1;
    thread_local std::vector<NewRows> found_storage;
    std::vector<NewRows>& found = found_storage;  // the calling thread's buffers, seen by all threads
    found.resize(static_cast<std::size_t>(std::max(threads, 1)));
    auto scan = [&](int r, int ranges) {
        NewRows& f = found[static_cast<std::size_t>(r)];
        f.clear();
        const std::size_t b = n * static_cast<std::size_t>(r) / ranges, e = n * static_cast<std::size_t>(r + 1) / ranges;
        for (std::size_t p = b; p < e; ++p) {
            const Vec3 xb = pose.to_body(position[p]);
            // Rounding margin: a row is rebuilt slightly before its allowance is used up.
            const double limit = allowance[p] * (1.0 - 1e-9);
            if (norm2(xb - reference[p]) <= limit * limit) continue;  // NaN (no row yet): rebuilt
            f.slot.push_back(static_cast<std::uint32_t>(p));
            f.allowance.push_back(build_row(mesh, grid, xb, radius[p], skin, f.triangle));
            f.reference.push_back(xb);
            f.end.push_back(static_cast<std::uint32_t>(f.triangle.size()));
        }
    };
#ifdef SCREWDEM_HAVE_OPENMP
    if (threads > 1) {
#pragma omp parallel num_threads(threads)
        {
            const int nt = omp_get_num_threads();
            for (int r = omp_get_thread_num(); r < threads; r += nt) scan(r, threads);
        }
    } else {
        scan(0, 1);
    }
#else
    threads = 1;
    scan(0, 1);
#endif
    // Written in slot order: the pool layout, like the rows, does not depend on the thread count.
    std::size_t rebuilt = 0;
    for (int r = 0; r < threads; ++r) {
        const NewRows& f = found[static_cast<std::size_t>(r)];
        std::uint32_t from = 0;
        for (std::size_t k = 0; k < f.slot.size(); ++k) {
            const std::uint32_t p = f.slot[k], c = f.end[k] - from;
            pairs = pairs - count[p] + c;
            if (c > capacity[p]) {
                begin[p] = static_cast<std::uint32_t>(triangle.size());
                capacity[p] = c + row_slack;
                triangle.resize(triangle.size() + capacity[p]);
            }
            std::copy(f.triangle.begin() + from, f.triangle.begin() + f.end[k], triangle.begin() + begin[p]);
            count[p] = c;
            reference[p] = f.reference[k];
            allowance[p] = f.allowance[k];
            from = f.end[k];
        }
        rebuilt += f.slot.size();
    }
    rows_built += rebuilt;
    // Rows that outgrew their room left holes behind: compact once the pool is twice its need.
    if (triangle.size() > 2 * (pairs + row_slack * n) + 4096) {
        std::vector<std::uint32_t> identity(n);
        for (std::size_t p = 0; p < n; ++p) identity[p] = static_cast<std::uint32_t>(p);
        follow_slots(identity);
    }
    return rebuilt;
}

void WallCandidates::follow_slots(std::span<const std::uint32_t> old_slot_of_new) {
    const std::size_t n = old_slot_of_new.size();
    std::vector<std::uint32_t> nb(n), nc(n), ncap(n), nt;
    std::vector<Vec3> nref(n, Vec3{std::numeric_limits<double>::quiet_NaN(), 0, 0});
    std::vector<double> nallow(n, 0.0);
    nt.reserve(pairs + row_slack * n);
    pairs = 0;
    for (std::size_t s = 0; s < n; ++s) {
        const std::uint32_t o = old_slot_of_new[s];
        nb[s] = static_cast<std::uint32_t>(nt.size());
        if (o != no_old_slot && o < count.size()) {
            nt.insert(nt.end(), triangle.begin() + begin[o], triangle.begin() + begin[o] + count[o]);
            nc[s] = count[o];
            nref[s] = reference[o];
            nallow[s] = allowance[o];
            pairs += count[o];
        }
        ncap[s] = nc[s] + row_slack;
        nt.resize(nt.size() + row_slack);
    }
    begin.swap(nb);
    count.swap(nc);
    capacity.swap(ncap);
    triangle.swap(nt);
    reference.swap(nref);
    allowance.swap(nallow);
}

WallCandidates all_pairs_candidates(const MeshWall& mesh, const std::vector<Vec3>& position,
                                    const std::vector<double>& radius, double skin) {
    WallCandidates c;
    const std::size_t n = position.size();
    c.begin.assign(n, 0);
    c.count.assign(n, 0);
    c.capacity.assign(n, 0);
    c.allowance.assign(n, skin);
    c.reference.resize(n);
    const auto& geo = mesh.geometry();
    for (std::size_t p = 0; p < n; ++p) {
        const Vec3 x = mesh.pose().to_body(position[p]);
        c.reference[p] = x;
        c.begin[p] = static_cast<std::uint32_t>(c.triangle.size());
        const double reach = radius[p] + skin;
        for (std::uint32_t t = 0; t < geo.size(); ++t)
            if (norm2(closest_point(geo[t], x).point - x) < reach * reach) c.triangle.push_back(t);
        c.count[p] = static_cast<std::uint32_t>(c.triangle.size()) - c.begin[p];
        c.capacity[p] = c.count[p];
        c.pairs += c.count[p];
    }
    return c;
}

}  // namespace screwdem::walls
