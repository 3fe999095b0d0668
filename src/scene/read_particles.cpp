#include <algorithm>
#include <cmath>
#include <numbers>

#include "screwdem/scene/size_moments.hpp"
#include "sections.hpp"
#include "suggest.hpp"

namespace screwdem::scene::detail {

namespace {

const char* axis_name(int k) { return k == 0 ? "x" : (k == 1 ? "y" : "z"); }
std::string got(double v) { return " (got " + format_number(v) + ")"; }

/// Random sequential addition of equal spheres saturates at a solid fraction of 0.3828
/// (Torquato, Uche & Stillinger 2006, Phys. Rev. E 74:061308, table I).
constexpr double random_insertion_limit = 0.3828;
/// No packing of equal spheres is denser than π / (3 √2) ≈ 0.7405 (Kepler conjecture, Hales 2005).
const double densest_packing = std::numbers::pi / (3.0 * std::numbers::sqrt2);
/// Random close packing of frictionless spheres, φ_J ≈ 0.64 (Scott & Kilgour 1969, J. Phys. D 2:863;
/// O'Hern et al. 2003, Phys. Rev. E 68:011306): a random dense fill cannot go beyond it, and walls
/// lower what a bounded region reaches.
constexpr double random_close_packing = 0.64;

/// Fails for every present key of the table not in `allowed`: it does not apply to `kind`.
void reject_all_but(const TableReader& r, const std::vector<std::string>& all, const std::vector<std::string>& allowed,
                    const std::string& kind, const std::string& fix) {
    for (const auto& k : all)
        if (std::find(allowed.begin(), allowed.end(), k) == allowed.end())
            r.reject(k, "does not apply to " + kind, fix);
}

}  // namespace

SizeDistribution read_size(const TableReader& r) {
    using K = SizeDistribution::Kind;
    SizeDistribution d;
    d.where = r.where();
    d.kind = r.choice<K>("kind",
                         {{"monodisperse", K::monodisperse},
                          {"bidisperse", K::bidisperse},
                          {"uniform", K::uniform},
                          {"normal", K::normal},
                          {"lognormal", K::lognormal}},
                         K::monodisperse);
    const std::vector<std::string> all{"radius",     "radius2",     "fraction2", "min_radius",
                                       "max_radius", "mean_radius", "sigma"};
    auto positive = [&](const char* key, const char* example) {
        const double v = r.required_number(key, std::string(key) + " = " + example + " (m)");
        r.check(v > 0.0, key, std::string(key) + " must be > 0 m" + got(v), std::string("e.g. ") + key + " = " + example);
        return v;
    };
    switch (d.kind) {
        case K::monodisperse:
            reject_all_but(r, all, {"radius"}, "size kind \"monodisperse\"", "remove it, or choose another size kind");
            d.radius = positive("radius", "0.002");
            break;
        case K::bidisperse:
            reject_all_but(r, all, {"radius", "radius2", "fraction2"}, "size kind \"bidisperse\"",
                           "remove it; bidisperse takes radius, radius2 and fraction2");
            d.radius = positive("radius", "0.002");
            d.radius2 = positive("radius2", "0.003");
            d.fraction2 = r.required_number("fraction2", "fraction2 = 0.5 (number fraction of radius2 particles)");
            r.check(d.fraction2 >= 0.0 && d.fraction2 <= 1.0, "fraction2",
                    "the number fraction of radius2 particles must lie in [0, 1]" + got(d.fraction2),
                    "e.g. fraction2 = 0.5");
            break;
        case K::uniform:
            reject_all_but(r, all, {"min_radius", "max_radius"}, "size kind \"uniform\"",
                           "remove it; uniform takes min_radius and max_radius");
            d.min_radius = positive("min_radius", "0.0015");
            d.max_radius = positive("max_radius", "0.0025");
            r.check(d.max_radius > d.min_radius, "max_radius",
                    "max_radius must exceed min_radius (" + format_number(d.min_radius) + " m)" + got(d.max_radius),
                    "swap them, or use kind = \"monodisperse\" for a single size");
            break;
        case K::normal:
        case K::lognormal: {
            const bool normal = d.kind == K::normal;
            const std::string kind = normal ? "size kind \"normal\"" : "size kind \"lognormal\"";
            reject_all_but(r, all, {"mean_radius", "sigma", "min_radius", "max_radius"}, kind,
                           "remove it; " + kind.substr(10) + " takes mean_radius, sigma, min_radius and max_radius");
            d.mean_radius = positive("mean_radius", "0.002");
            d.sigma = r.required_number("sigma", normal ? "sigma = 0.0002 (standard deviation of r, m)"
                                                        : "sigma = 0.1 (standard deviation of ln r)");
            r.check(d.sigma > 0.0, "sigma", "sigma must be > 0" + got(d.sigma),
                    "give a positive spread, or use kind = \"monodisperse\"");
            // Default truncation at ±3σ (of r, or of ln r for lognormal: mean_radius is the median).
            d.min_radius = r.number("min_radius",
                                    normal ? d.mean_radius - 3.0 * d.sigma : d.mean_radius * std::exp(-3.0 * d.sigma));
            d.max_radius = r.number("max_radius",
                                    normal ? d.mean_radius + 3.0 * d.sigma : d.mean_radius * std::exp(3.0 * d.sigma));
            r.check(d.min_radius > 0.0, "min_radius",
                    "the lower truncation radius must be > 0 m" + got(d.min_radius) +
                        (r.has("min_radius") ? "" : "; the default mean_radius - 3 sigma is not positive"),
                    "give min_radius > 0 explicitly, or a smaller sigma");
            r.check(d.max_radius > d.min_radius, "max_radius",
                    "max_radius must exceed min_radius (" + format_number(d.min_radius) + " m)" + got(d.max_radius),
                    "widen the truncation interval");
            r.check(d.mean_radius > d.min_radius && d.mean_radius < d.max_radius, "mean_radius",
                    "mean_radius must lie between min_radius and max_radius" + got(d.mean_radius),
                    "adjust the truncation bounds");
            break;
        }
    }
    return d;
}

Region read_region(const TableReader& r) {
    using K = Region::Kind;
    Region g;
    g.where = r.where();
    g.kind = r.choice<K>("kind", {{"box", K::box}, {"cylinder", K::cylinder}}, K::box);
    const std::vector<std::string> all{"lo", "hi", "axis_point", "axis_dir", "radius", "inner_radius", "length"};
    if (g.kind == K::box) {
        reject_all_but(r, all, {"lo", "hi"}, "a box region", "remove it, or set kind = \"cylinder\"");
        g.lo = r.required_vec3("lo", "lo = [x, y, z] (lower corner, m)");
        g.hi = r.required_vec3("hi", "hi = [x, y, z] (upper corner, m)");
        for (int k = 0; k < 3; ++k)
            r.check(g.hi[k] > g.lo[k], "hi",
                    std::string("region hi must exceed lo along ") + axis_name(k) + " (lo = " + format_number(g.lo[k]) +
                        ", hi = " + format_number(g.hi[k]) + ")",
                    "make every component of hi larger than the one of lo");
    } else {
        reject_all_but(r, all, {"axis_point", "axis_dir", "radius", "inner_radius", "length"}, "a cylinder region",
                       "remove it, or set kind = \"box\"");
        g.axis_point = r.required_vec3("axis_point", "axis_point = [x, y, z] (centre of the first end face, m)");
        g.axis_dir = r.required_vec3("axis_dir", "axis_dir = [1, 0, 0] (direction of the axis)");
        r.check(norm(g.axis_dir) > 0.0, "axis_dir", "axis_dir must not be the zero vector", "e.g. axis_dir = [1, 0, 0]");
        g.axis_dir = normalized(g.axis_dir);
        g.radius = r.required_number("radius", "radius = 0.02 (m)");
        r.check(g.radius > 0.0, "radius", "the cylinder radius must be > 0 m" + got(g.radius), "e.g. radius = 0.02");
        g.inner_radius = r.number("inner_radius", 0.0);
        r.check(g.inner_radius >= 0.0 && g.inner_radius < g.radius, "inner_radius",
                "inner_radius must lie in [0, radius = " + format_number(g.radius) + ")" + got(g.inner_radius),
                "e.g. inner_radius = 0 for a full cylinder");
        g.length = r.required_number("length", "length = 0.1 (m, along axis_dir from axis_point)");
        r.check(g.length > 0.0, "length", "the cylinder length must be > 0 m" + got(g.length), "e.g. length = 0.1");
    }
    return g;
}

void region_bounds(const Region& g, Vec3& lo, Vec3& hi) {
    if (g.kind == Region::Kind::box) {
        lo = g.lo;
        hi = g.hi;
        return;
    }
    // The end disks of radius R normal to d reach R sqrt(1 - d_k^2) along axis k.
    const Vec3 d = normalized(g.axis_dir);
    const Vec3 p0 = g.axis_point, p1 = g.axis_point + g.length * d;
    for (int k = 0; k < 3; ++k) {
        const double ext = g.radius * std::sqrt(std::max(0.0, 1.0 - d[k] * d[k]));
        lo[k] = std::min(p0[k], p1[k]) - ext;
        hi[k] = std::max(p0[k], p1[k]) + ext;
    }
}

namespace {

/// The target of a kind = "fill" insertion (count or volume fraction) and whether its method can reach it.
void read_fill_target(const TableReader& r, InsertionSpec& s) {
    using M = InsertionSpec::Method;
    const std::string fix = "remove it, or set kind = \"rate\"";
    for (const char* k : {"mass_rate", "start_time", "end_time"})
        r.reject(k, "applies only to kind = \"rate\" insertion", fix);
    for (const char* k : {"level_mass", "level_region"})
        r.reject(k, "applies only to kind = \"rate\" insertion (a level-controlled supply)", fix);
    const bool has_count = r.has("count"), has_fraction = r.has("volume_fraction");
    if (!has_count && !has_fraction)
        r.fail_here("a fill insertion needs a target: 'count' or 'volume_fraction'",
                    "add count = <number of particles> or volume_fraction = <solid fraction of the region>");
    if (has_count && has_fraction)
        r.fail("volume_fraction", "give either 'count' or 'volume_fraction', not both", "remove one of the two targets");
    s.count = r.count("count").value_or(0);
    s.volume_fraction = r.number("volume_fraction", 0.0);
    if (has_count) r.check(s.count > 0, "count", "count must be > 0", "e.g. count = 2000");
    if (has_fraction)
        r.check(s.volume_fraction > 0.0 && s.volume_fraction < 1.0, "volume_fraction",
                "volume_fraction must lie in (0, 1)" + got(s.volume_fraction), "e.g. volume_fraction = 0.3");
    if (s.method == M::dense) {
        r.check(has_fraction, "count", "method = \"dense\" grows the particles to a solid fraction, not a count",
                "replace count with volume_fraction = <solid fraction of the region's free volume, up to 0.64>");
        r.check(s.volume_fraction <= random_close_packing, "volume_fraction",
                "volume_fraction " + format_number(s.volume_fraction) +
                    " is above the random close packing of frictionless spheres, 0.64, which a random dense fill "
                    "cannot exceed (walls lower it further)",
                "use volume_fraction <= 0.64 (0.58 to 0.62 relaxes quickly); an ordered packing needs method = "
                "\"lattice\"");
        s.overlap_tolerance = r.number("overlap_tolerance", s.overlap_tolerance);
        r.check(s.overlap_tolerance > 0.0 && s.overlap_tolerance <= 0.05, "overlap_tolerance",
                "overlap_tolerance must lie in (0, 0.05] (largest overlap / radius)" + got(s.overlap_tolerance),
                "e.g. overlap_tolerance = 0.005");
    } else {
        r.reject("overlap_tolerance", "applies only to method = \"dense\"", "remove it, or set method = \"dense\"");
    }
    // Solid fraction the target implies, against what the insertion method can reach.
    const double phi = has_fraction ? s.volume_fraction
                                    : static_cast<double>(s.count) * mean_particle_volume(s.size) / s.region.volume();
    const double limit = s.method == M::random  ? random_insertion_limit
                         : s.method == M::dense ? random_close_packing
                                                : densest_packing;
    const std::string key = has_fraction ? "volume_fraction" : "count";
    r.check(phi <= limit, key,
            "the particles cannot fit: the target solid fraction is " + format_number(std::round(phi * 1000) / 1000) +
                " (particle volume / region volume), above the " + format_number(limit) + " that " +
                (s.method == M::random ? "random insertion can reach (jamming limit of random sequential addition)"
                                       : "any sphere packing can reach"),
            s.method == M::random ? "lower the target, enlarge the region, or use method = \"lattice\""
                                  : "lower the target or enlarge the region");
}

/// The supply of a kind = "rate" insertion: mass rate, times and the level control.
void read_rate_supply(const TableReader& r, InsertionSpec& s) {
    using M = InsertionSpec::Method;
    const std::string fix = "remove it; a rate insertion is set by mass_rate, start_time and end_time";
    for (const char* k : {"count", "volume_fraction"}) r.reject(k, "applies only to kind = \"fill\" insertion", fix);
    r.reject("overlap_tolerance", "applies only to kind = \"fill\" insertion with method = \"dense\"", fix);
    r.check(s.method != M::dense, "method", "method = \"dense\" applies only to kind = \"fill\" insertion",
            "remove method, or set kind = \"fill\"");
    s.mass_rate = r.required_number("mass_rate", "mass_rate = 0.01 (kg/s)");
    r.check(s.mass_rate > 0.0, "mass_rate", "mass_rate must be > 0 kg/s" + got(s.mass_rate), "e.g. mass_rate = 0.01");
    s.start_time = r.number("start_time", s.start_time);
    r.check(s.start_time >= 0.0, "start_time", "start_time must be >= 0 s" + got(s.start_time), "e.g. start_time = 0");
    s.end_time = r.number("end_time", s.end_time);
    r.check(s.end_time > s.start_time, "end_time",
            "end_time must be later than start_time (" + format_number(s.start_time) + " s)" + got(s.end_time),
            "give the time the insertion stops, in s");
    // Level-controlled supply (a refill that keeps the hopper's fill at a target).
    s.level_region = s.region;
    if (r.has("level_mass")) {
        s.level_mass = r.number("level_mass", 0.0);
        r.check(s.level_mass > 0.0, "level_mass",
                "level_mass must be > 0 kg (the mass to keep inside level_region)" + got(s.level_mass),
                "e.g. level_mass = 0.05 (kg), or remove it for a constant mass_rate");
        if (auto level = r.table("level_region", "insertion.level_region")) s.level_region = read_region(*level);
    } else if (r.has("level_region")) {
        r.fail("level_region",
               "level_region is where a level-controlled supply measures its fill, but no "
               "level_mass (the target) is given",
               "add level_mass = <kg to keep inside level_region>, or remove level_region");
    }
}

/// Every inserted particle must lie in the domain, and a whole particle must fit in the region
/// (`region` is the reader of the insertion's region table, `r` the insertion's).
void check_region_fits(const TableReader& r, const TableReader& region, const InsertionSpec& s, const domain::Box& box) {
    Vec3 lo, hi;
    region_bounds(s.region, lo, hi);
    const double eps = 1e-12 * std::max(1.0, norm(box.hi - box.lo));
    for (int k = 0; k < 3; ++k) {
        if (lo[k] >= box.lo[k] - eps && hi[k] <= box.hi[k] + eps) continue;
        // Blame the corner that crosses for a box (it may come from a --set); the region for a cylinder.
        const bool box_region = s.region.kind == Region::Kind::box;
        const char* key = !box_region ? "region" : (lo[k] < box.lo[k] - eps ? "lo" : "hi");
        const TableReader& at = box_region ? region : r;
        at.fail(key,
                std::string("the region of [[insertion]] ") + r.path().substr(r.path().rfind('.') + 1) +
                    " extends outside the domain along " + axis_name(k) + ": region " + axis_name(k) + " in [" +
                    format_number(lo[k]) + ", " + format_number(hi[k]) + "] m, domain [" + format_number(box.lo[k]) +
                    ", " + format_number(box.hi[k]) + "] m",
                "move or shrink the region so that it lies inside [domain], or enlarge the domain");
    }
    const double rmax = largest_radius(s.size);
    double thinnest = 0.0;
    if (s.region.kind == Region::Kind::box) thinnest = std::min({hi.x - lo.x, hi.y - lo.y, hi.z - lo.z});
    else thinnest = std::min(s.region.radius - s.region.inner_radius, s.region.length);
    r.check(thinnest >= 2.0 * rmax, "region",
            "particles of radius " + format_number(rmax) + " m cannot fit: the region is only " +
                format_number(thinnest) + " m thick",
            "make the region at least one particle diameter (" + format_number(2 * rmax) + " m) thick in every direction");
}

}  // namespace

std::vector<InsertionSpec> read_insertions(const TableReader& root, const MaterialNames& materials,
                                           const domain::Box& box) {
    using K = InsertionSpec::Kind;
    using M = InsertionSpec::Method;
    std::vector<InsertionSpec> out;
    for (const TableReader& r : root.tables("insertion", "insertion")) {
        InsertionSpec s;
        s.where = r.where();
        s.kind = r.choice<K>("kind", {{"fill", K::fill}, {"rate", K::rate}}, K::fill);
        s.method = r.choice<M>("method", {{"random", M::random}, {"lattice", M::lattice}, {"dense", M::dense}},
                               M::random);
        s.material = read_material_name(r, "material", materials);
        auto size = r.table("size", "insertion.size");
        if (!size) r.missing("size", "size = { kind = \"monodisperse\", radius = 0.002 } (m)");
        s.size = read_size(*size);
        auto region = r.table("region", "insertion.region");
        if (!region) r.missing("region", "region = { kind = \"box\", lo = [x, y, z], hi = [x, y, z] } (m)");
        s.region = read_region(*region);

        if (s.kind == K::fill) read_fill_target(r, s);
        else read_rate_supply(r, s);
        s.velocity = r.vec3("velocity").value_or(s.velocity);
        s.seed = r.count("seed").value_or(s.seed);
        check_region_fits(r, *region, s, box);
        out.push_back(s);
    }
    return out;
}

std::vector<ImportSpec> read_imports(const TableReader& root, const MaterialNames& materials,
                                     const std::filesystem::path& base_dir) {
    std::vector<ImportSpec> out;
    for (const TableReader& r : root.tables("import", "import")) {
        ImportSpec s;
        s.where = r.where();
        s.file = resolve_file(r, "file", base_dir);
        s.format = r.choice<std::string>("format", {{"auto", "auto"}, {"lammps-data", "lammps-data"}, {"csv", "csv"}},
                                         s.format);
        s.material = read_material_name(r, "material", materials);
        s.density = r.number("density", s.density);
        r.check(s.density >= 0.0, "density", "density must be >= 0 kg/m^3" + got(s.density),
                "give kg/m^3, or 0 to take it from the file or the material");
        out.push_back(s);
    }
    return out;
}

std::vector<OutletSpec> read_outlets(const TableReader& root) {
    std::vector<OutletSpec> out;
    for (const TableReader& r : root.tables("outlet", "outlet")) {
        OutletSpec s;
        s.where = r.where();
        s.name = r.string("name").value_or(out.empty() ? "outlet" : "outlet" + std::to_string(out.size()));
        r.check(!s.name.empty(), "name", "the outlet name is empty", "e.g. name = \"bottom\"");
        for (const auto& p : out)
            r.check(p.name != s.name, "name",
                    "outlet name '" + s.name + "' is used twice (first at " + p.where.str() + ")",
                    "give each [[outlet]] a unique name");
        auto region = r.table("region", "outlet.region");
        if (!region) r.missing("region", "region = { kind = \"box\", lo = [x, y, z], hi = [x, y, z] } (m)");
        s.region = read_region(*region);
        out.push_back(s);
    }
    return out;
}

std::string resolve_file(const TableReader& r, std::string_view key, const std::filesystem::path& base_dir) {
    const std::string given = r.required_string(key, std::string(key) + " = \"<path relative to the case file>\"");
    r.check(!given.empty(), key, "the file name is empty", "give a path relative to the case file");
    std::filesystem::path p(given);
    if (p.is_relative()) p = base_dir / p;
    p = std::filesystem::absolute(p).lexically_normal();
    std::error_code ec;
    r.check(std::filesystem::is_regular_file(p, ec), key,
            "file '" + given + "' not found (looked for " + p.string() + ")",
            "paths are relative to the directory of the case file; check the name");
    return p.string();
}

}  // namespace screwdem::scene::detail
