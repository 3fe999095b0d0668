#include <cmath>
#include <string>

#include "sections.hpp"
#include "suggest.hpp"

namespace screwdem::scene::detail {

namespace {

const char* axis_name(int k) { return k == 0 ? "x" : (k == 1 ? "y" : "z"); }

std::string got(double v) { return " (got " + format_number(v) + ")"; }

}  // namespace

std::string read_material_name(const TableReader& r, std::string_view key, const MaterialNames& materials) {
    const std::string name = r.required_string(key, std::string(key) + " = \"<name of a [[materials]] entry>\"");
    for (const auto& m : materials)
        if (m == name) return name;
    r.fail(key, "unknown material '" + name + "'", suggestion(name, materials, "materials (from [[materials]])"));
}

std::vector<MaterialSpec> read_materials(const TableReader& root) {
    std::vector<MaterialSpec> out;
    for (const TableReader& r : root.tables("materials", "materials")) {
        MaterialSpec m;
        m.where = r.where();
        m.name = r.required_string("name", "name = \"glass\"");
        r.check(!m.name.empty(), "name", "material name is empty", "give the material a name, e.g. name = \"glass\"");
        for (const auto& previous : out)
            r.check(previous.name != m.name, "name",
                    "material '" + m.name + "' is defined twice (first at " + previous.where.str() + ")",
                    "give each [[materials]] entry a unique name");
        m.youngs_modulus = r.required_number("youngs_modulus", "youngs_modulus = 5e6 (Young's modulus in Pa)");
        r.check(m.youngs_modulus > 0, "youngs_modulus", "Young's modulus must be > 0 Pa" + got(m.youngs_modulus),
                "give E in Pa, e.g. youngs_modulus = 5e6");
        m.poisson_ratio = r.number("poisson_ratio", m.poisson_ratio);
        r.check(m.poisson_ratio > -1.0 && m.poisson_ratio < 0.5, "poisson_ratio",
                "Poisson's ratio must lie in (-1, 0.5)" + got(m.poisson_ratio),
                "typical solids have 0.2 to 0.4, e.g. poisson_ratio = 0.3");
        m.density = r.required_number("density", "density = 2500 (kg/m^3)");
        r.check(m.density > 0, "density", "density must be > 0 kg/m^3" + got(m.density), "e.g. density = 2500 for glass");
        out.push_back(m);
    }
    if (out.empty())
        root.missing("materials",
                     "add at least one\n  [[materials]]\n  name = \"glass\"\n  youngs_modulus = 5e6\n"
                     "  poisson_ratio = 0.3\n  density = 2500");
    return out;
}

void read_domain(const TableReader& root, const MaterialNames& materials, Scene& scene) {
    auto d = root.table("domain", "domain");
    if (!d) root.missing("domain", "add [domain] with lo = [x, y, z] and hi = [x, y, z] (corners in m)");
    scene.box_where = d->where();
    scene.box.lo = d->required_vec3("lo", "lo = [0.0, 0.0, 0.0] (lower corner, m)");
    scene.box.hi = d->required_vec3("hi", "hi = [0.1, 0.1, 0.1] (upper corner, m)");
    for (int k = 0; k < 3; ++k)
        d->check(scene.box.hi[k] > scene.box.lo[k], "hi",
                 std::string("domain.hi must exceed domain.lo along ") + axis_name(k) +
                     " (lo = " + format_number(scene.box.lo[k]) + ", hi = " + format_number(scene.box.hi[k]) + ")",
                 "make every component of hi larger than the one of lo");

    const std::vector<std::string> kinds{"periodic", "walls", "open"};
    auto boundary_of = [&](const toml::node& n, int k) {
        const std::string what = k < 0 ? "'boundary'" : std::string("boundary along ") + axis_name(k);
        if (!n.is_string())
            d->fail("boundary", what + " must be a string, not " + describe_type(n),
                    "write boundary = [\"periodic\", \"periodic\", \"walls\"] or boundary = \"walls\"");
        const std::string v = *n.value<std::string>();
        for (std::size_t i = 0; i < kinds.size(); ++i)
            if (kinds[i] == v) return static_cast<domain::Boundary>(i);
        d->fail("boundary", what + " '" + v + "' is not a boundary kind", suggestion(v, kinds, "kinds"));
    };
    if (const toml::node* b = d->node("boundary")) {
        if (const toml::array* a = b->as_array()) {
            d->check(a->size() == 3, "boundary", "'boundary' needs one entry per axis, not " + std::to_string(a->size()),
                     "write boundary = [\"periodic\", \"periodic\", \"walls\"] (x, y, z)");
            for (int k = 0; k < 3; ++k) scene.box.boundary[k] = boundary_of(*a->get(static_cast<std::size_t>(k)), k);
        } else {
            scene.box.boundary.fill(boundary_of(*b, -1));
        }
    }

    bool any_walls = false;
    for (int k = 0; k < 3; ++k) any_walls = any_walls || scene.box.boundary[k] == domain::Boundary::walls;
    if (d->has("wall_material")) scene.wall_material = read_material_name(*d, "wall_material", materials);
    else if (any_walls && materials.size() == 1) scene.wall_material = materials.front();
    else if (any_walls)
        d->missing("wall_material",
                   "the box has plane walls and there are several materials: write "
                   "wall_material = \"<name>\"");
    scene.gravity = d->vec3("gravity").value_or(scene.gravity);
    // Standard gravity g0 = 9.80665 m/s^2 (CGPM 1901). Beyond 10^4 g0 (ultracentrifuges reach more,
    // granular flows never do) the value is almost certainly a unit slip, e.g. mm/s^2.
    const double g = norm(scene.gravity), g0 = 9.80665;
    d->check(g <= 1e4 * g0, "gravity",
             "|gravity| = " + format_number(g) + " m/s^2 = " + format_number(std::round(g / g0)) +
                 " g is above 10^4 g (g = 9.80665 m/s^2)",
             "give the acceleration in m/s^2, e.g. gravity = [0, 0, -9.81]");
}

ContactSpec read_contact(const TableReader& root) {
    ContactSpec c;
    auto r = root.table("contact", "contact");
    if (!r) return c;
    c.where = r->where();
    c.normal = r->choice<NormalModel>("normal", {{"hertz", NormalModel::hertz}, {"linear", NormalModel::linear}},
                                      c.normal);
    c.tangential_spring = r->choice<TangentialSpring>("tangential_spring",
                                                      {{"incremental", TangentialSpring::incremental},
                                                       {"rescaled", TangentialSpring::rescaled}},
                                                      c.tangential_spring);
    c.lever_arm = r->choice<LeverArm>("lever_arm",
                                      {{"radius", LeverArm::radius},
                                       {"radius_minus_half_overlap", LeverArm::radius_minus_half_overlap}},
                                      c.lever_arm);
    c.clamp_normal_force = r->boolean("clamp_normal_force").value_or(c.clamp_normal_force);
    c.tangential_damping = r->boolean("tangential_damping").value_or(c.tangential_damping);
    c.rolling = r->choice<RollingModel>("rolling",
                                        {{"none", RollingModel::none},
                                         {"constant_torque", RollingModel::constant_torque},
                                         {"epsd", RollingModel::elastic_plastic_spring_dashpot}},
                                        c.rolling);
    c.cohesion = r->choice<CohesionModel>("cohesion",
                                          {{"none", CohesionModel::none},
                                           {"sjkr", CohesionModel::simplified_jkr},
                                           {"jkr", CohesionModel::jkr}},
                                          c.cohesion);
    return c;
}

std::vector<InteractionSpec> read_interactions(const TableReader& root, const ContactSpec& contact,
                                               const MaterialNames& materials) {
    std::vector<InteractionSpec> out;
    const bool linear = contact.normal == NormalModel::linear;
    for (const TableReader& r : root.tables("interactions", "interactions")) {
        InteractionSpec s;
        s.where = r.where();
        s.a = read_material_name(r, "a", materials);
        s.b = read_material_name(r, "b", materials);
        for (const auto& p : out)
            r.check(!((p.a == s.a && p.b == s.b) || (p.a == s.b && p.b == s.a)), "b",
                    "the pair ('" + s.a + "', '" + s.b + "') already has coefficients (at " + p.where.str() + ")",
                    "give each pair of materials one [[interactions]] entry (the order of a and b does not matter)");

        s.restitution = r.number("restitution", s.restitution);
        r.check(s.restitution > 0.0 && s.restitution <= 1.0, "restitution",
                "the coefficient of restitution must lie in (0, 1]" + got(s.restitution),
                "e.g. restitution = 0.5 (1 = elastic)");
        s.friction = r.number("friction", s.friction);
        r.check(s.friction >= 0.0, "friction", "the friction coefficient must be >= 0" + got(s.friction),
                "e.g. friction = 0.5 (0 = frictionless)");

        const std::string rolling_fix =
            "remove it, or choose a rolling model in [contact]: rolling = \"constant_torque\" or \"epsd\"";
        if (contact.rolling == RollingModel::none)
            r.reject("rolling_friction", "has no effect while contact.rolling = \"none\"", rolling_fix);
        s.rolling_friction = r.number("rolling_friction", s.rolling_friction);
        r.check(s.rolling_friction >= 0.0, "rolling_friction",
                "rolling friction must be >= 0" + got(s.rolling_friction), "e.g. rolling_friction = 0.1");
        if (contact.rolling != RollingModel::elastic_plastic_spring_dashpot)
            r.reject("rolling_damping", "applies only to contact.rolling = \"epsd\"",
                     "remove it, or set rolling = \"epsd\" in [contact]");
        s.rolling_damping = r.number("rolling_damping", s.rolling_damping);
        r.check(s.rolling_damping >= 0.0, "rolling_damping", "rolling damping must be >= 0" + got(s.rolling_damping),
                "e.g. rolling_damping = 0.3");

        if (contact.cohesion != CohesionModel::simplified_jkr)
            r.reject("cohesion_energy_density", "applies only to contact.cohesion = \"sjkr\"",
                     "remove it, or set cohesion = \"sjkr\" in [contact]");
        s.cohesion_energy_density = r.number("cohesion_energy_density", s.cohesion_energy_density);
        r.check(s.cohesion_energy_density >= 0.0, "cohesion_energy_density",
                "the cohesion energy density must be >= 0 J/m^3" + got(s.cohesion_energy_density),
                "e.g. cohesion_energy_density = 1e5");
        if (contact.cohesion != CohesionModel::jkr)
            r.reject("surface_energy", "applies only to contact.cohesion = \"jkr\"",
                     "remove it, or set cohesion = \"jkr\" in [contact]");
        s.surface_energy = r.number("surface_energy", s.surface_energy);
        r.check(s.surface_energy >= 0.0, "surface_energy",
                "the surface energy must be >= 0 J/m^2" + got(s.surface_energy), "e.g. surface_energy = 0.05");

        if (!linear) {
            const std::string fix =
                "remove it (Hertz stiffness follows from the materials), or set normal = \"linear\" in [contact]";
            r.reject("normal_stiffness", "applies only to contact.normal = \"linear\"", fix);
            r.reject("tangential_stiffness_ratio", "applies only to contact.normal = \"linear\"", fix);
        } else {
            s.normal_stiffness = r.required_number(
                "normal_stiffness", "contact.normal = \"linear\" needs normal_stiffness = <k_n in N/m>, e.g. 1e4");
            r.check(s.normal_stiffness > 0.0, "normal_stiffness",
                    "the normal stiffness must be > 0 N/m" + got(s.normal_stiffness), "e.g. normal_stiffness = 1e4");
            s.tangential_stiffness_ratio = r.number("tangential_stiffness_ratio", s.tangential_stiffness_ratio);
            r.check(s.tangential_stiffness_ratio > 0.0, "tangential_stiffness_ratio",
                    "k_t / k_n must be > 0" + got(s.tangential_stiffness_ratio),
                    "e.g. tangential_stiffness_ratio = 0.2857 (2/7)");
        }
        out.push_back(s);
    }
    return out;
}

TimeSpec read_time(const TableReader& root) {
    TimeSpec t;
    auto r = root.table("time", "time");
    if (!r) root.missing("time", "add [time] with end_time = <simulated time in s>");
    t.where = r->where();
    if (auto dt = r->number("dt")) {
        r->check(*dt > 0.0, "dt", "the time step must be > 0 s" + got(*dt),
                 "give dt in seconds, e.g. dt = 1e-5, or remove it to use rayleigh_fraction");
        r->reject("rayleigh_fraction", "cannot be combined with an explicit dt",
                  "give either dt (s) or rayleigh_fraction (dt / Rayleigh time), not both");
        t.dt = *dt;
    }
    t.rayleigh_fraction = r->number("rayleigh_fraction", t.rayleigh_fraction);
    r->check(t.rayleigh_fraction > 0.0 && t.rayleigh_fraction <= 1.0, "rayleigh_fraction",
             "rayleigh_fraction must lie in (0, 1]" + got(t.rayleigh_fraction), "typical values are 0.1 to 0.3");
    t.end_time = r->required_number("end_time", "end_time = 0.5 (simulated time in s)");
    r->check(t.end_time > 0.0, "end_time", "end_time must be > 0 s" + got(t.end_time), "e.g. end_time = 0.5");
    t.max_impact_speed = r->number("max_impact_speed", t.max_impact_speed);
    r->check(t.max_impact_speed > 0.0, "max_impact_speed", "max_impact_speed must be > 0 m/s" + got(t.max_impact_speed),
             "e.g. max_impact_speed = 1.0");
    return t;
}

NeighbourSpec read_neighbour(const TableReader& root) {
    NeighbourSpec n;
    auto r = root.table("neighbour", "neighbour");
    if (!r) return n;
    n.where = r->where();
    n.skin = r->number("skin", n.skin);
    r->check(n.skin >= 0.0, "skin", "the Verlet skin must be >= 0 m" + got(n.skin),
             "e.g. skin = 0.0004, or 0 for 0.1 x the mean diameter");
    const std::uint64_t every = r->count("sort_every").value_or(n.sort_every);
    r->check(every <= 0xFFFFFFFFull, "sort_every", "sort_every is too large",
             "use a step count below 4294967296, or 0 for never");
    n.sort_every = static_cast<std::uint32_t>(every);
    return n;
}

namespace {

/// The snapshot schedule beyond snapshot_interval and what snapshots hold (docs/case-format.md,
/// [output]). The range of snapshot_times against time.end_time is checked by cross_checks.
void read_snapshot_options(const TableReader& r, OutputSpec& o) {
    if (r.has("snapshot_every_steps")) {
        o.snapshot_every_steps = *r.count("snapshot_every_steps");
        r.check(o.snapshot_every_steps > 0, "snapshot_every_steps", "snapshot_every_steps must be >= 1 step (got 0)",
                "give a step count, e.g. snapshot_every_steps = 1000, or remove the key");
        r.check(!(o.snapshot_interval > 0), "snapshot_every_steps",
                "snapshot_every_steps cannot be combined with snapshot_interval = " + format_number(o.snapshot_interval) +
                    " s: both set the regular spacing of snapshots",
                "give either snapshot_interval (s) or snapshot_every_steps (steps), not both; snapshot_times may be "
                "added to either");
    }
    o.snapshot_times = r.numbers("snapshot_times").value_or(std::vector<double>{});
    for (std::size_t k = 0; k < o.snapshot_times.size(); ++k) {
        const double t = o.snapshot_times[k];
        r.check(t >= 0.0, "snapshot_times", "element " + std::to_string(k) + " of 'snapshot_times' is negative" + got(t),
                "give simulated times in s from 0 to time.end_time");
        if (k > 0)
            r.check(t > o.snapshot_times[k - 1], "snapshot_times",
                    "snapshot_times must be strictly increasing: element " + std::to_string(k) + " (" +
                        format_number(t) + " s) does not follow element " + std::to_string(k - 1) + " (" +
                        format_number(o.snapshot_times[k - 1]) + " s)",
                    t == o.snapshot_times[k - 1] ? "remove the repeated time" : "sort the times in increasing order");
    }
    r.check(o.snapshot_times.size() <= 100000, "snapshot_times", "at most 100000 listed times",
            "use snapshot_interval or snapshot_every_steps for regular snapshots");
    if (const toml::node* n = r.node("snapshot_fields")) {
        const std::vector<std::string> fields{"force", "torque"};
        const std::string example = "snapshot_fields = [\"force\", \"torque\"]";
        const toml::array* a = n->as_array();
        if (!a)
            r.fail("snapshot_fields", "'snapshot_fields' must be an array of strings, not " + describe_type(*n),
                   "write " + example);
        for (std::size_t k = 0; k < a->size(); ++k) {
            const toml::node& e = *a->get(k);
            const std::string path = r.key_path("snapshot_fields");
            auto fail = [&](const std::string& what, const std::string& fix) {
                throw InputError(r.context().locate(path, e.source()), path, what, fix);
            };
            if (!e.is_string())
                fail("element " + std::to_string(k) + " of 'snapshot_fields' must be a string, not " + describe_type(e),
                     "write " + example);
            const std::string v = *e.value<std::string>();
            if (v == "contacts")
                fail("'contacts' is not a per-particle field", "set snapshot_contacts = true for the contact list");
            if (v != "force" && v != "torque")
                fail("'" + v + "' is not a snapshot field", suggestion(v, fields, "fields"));
            bool& flag = v == "force" ? o.snapshot_force : o.snapshot_torque;
            if (flag) fail("snapshot field '" + v + "' is listed twice", "list each field once");
            flag = true;
        }
    }
    o.snapshot_contacts = r.boolean("snapshot_contacts").value_or(false);
}

}  // namespace

OutputSpec read_output(const TableReader& root) {
    OutputSpec o;
    auto r = root.table("output", "output");
    if (!r) return o;
    o.where = r->where();
    auto interval = [&](const char* key, double fallback) {
        const double v = r->number(key, fallback);
        r->check(v >= 0.0, key, std::string(key) + " must be >= 0 s" + got(v), "give seconds, or 0 for the default");
        if (r->has(key)) o.interval_where.emplace_back(r->key_path(key), r->where(key));
        return v;
    };
    o.snapshot_interval = interval("snapshot_interval", o.snapshot_interval);
    o.timeseries_interval = interval("timeseries_interval", o.timeseries_interval);
    o.checkpoint_interval = interval("checkpoint_interval", o.checkpoint_interval);
    o.log_interval = interval("log_interval", o.log_interval);
    o.startup_time = interval("startup_time", o.startup_time);
    o.flow_axis = r->choice<int>("flow_axis", {{"x", 0}, {"y", 1}, {"z", 2}}, 0);
    o.flow_planes = r->numbers("flow_planes").value_or(std::vector<double>{});
    r->check(o.flow_planes.size() <= 1000, "flow_planes", "at most 1000 planes", "give fewer planes");
    read_snapshot_options(*r, o);
    return o;
}

}  // namespace screwdem::scene::detail
