#include <cmath>

#include "screwdem/core/constants.hpp"
#include "sections.hpp"
#include "suggest.hpp"

namespace screwdem::scene::detail {

namespace {

std::string got(double v) { return " (got " + format_number(v) + ")"; }

/// Generator parameters as (key, text) pairs: numbers in shortest round-trip form, so the generator
/// parses back exactly the double that was written.
std::vector<std::pair<std::string, std::string>> read_parameters(const TableReader& r) {
    std::vector<std::pair<std::string, std::string>> out;
    const toml::table* t = r.raw_table("parameters");
    if (!t) return out;
    for (auto&& [k, v] : *t) {
        const std::string key(k.str());
        const std::string path = r.key_path("parameters") + "." + key;
        std::string text;
        if (v.is_integer()) text = std::to_string(*v.value<std::int64_t>());
        else if (v.is_floating_point()) text = format_number(*v.value<double>());
        else if (v.is_boolean()) text = *v.value<bool>() ? "true" : "false";
        else if (v.is_string()) text = *v.value<std::string>();
        else
            throw InputError(r.context().locate(path, v.source()), path,
                             "generator parameter '" + key + "' must be a number (SI units), not " + describe_type(v),
                             "write " + key + " = <value in m, rad, ...>");
        out.emplace_back(key, text);
    }
    return out;
}

/// Where the mesh comes from: a file, or a generator and its parameters.
void read_source(const TableReader& r, MeshWallSpec& m, const std::filesystem::path& base_dir) {
    const bool has_file = r.has("file"), has_generator = r.has("generator");
    if (has_file && has_generator)
        r.fail("generator", "a mesh comes from a file or from a generator, not both",
               "remove either 'file' or 'generator'");
    if (!has_file && !has_generator)
        r.fail_here("a mesh needs a 'file' or a 'generator'",
                    "add file = \"<STL/OFF/OBJ path>\" or generator = \"screw\" | \"barrel\" | \"hopper\"");
    if (has_file) {
        r.reject("parameters", "applies only to generated meshes", "remove it, or use generator = ... instead of file");
        m.file = resolve_file(r, "file", base_dir);
    } else {
        m.generator = r.choice<std::string>("generator",
                                            {{"screw", "screw"}, {"barrel", "barrel"}, {"hopper", "hopper"}}, "");
        m.generator_parameters = read_parameters(r);
    }
}

/// The motion (fixed, rotate, translate), its keys checked against it, and the start time.
void read_motion(const TableReader& r, MeshWallSpec& m) {
    using Motion = MeshWallSpec::Motion;
    m.motion = r.choice<Motion>("motion",
                                {{"fixed", Motion::fixed}, {"rotate", Motion::rotate}, {"translate", Motion::translate}},
                                Motion::fixed);
    if (m.motion != Motion::rotate) {
        const std::string fix = "remove it, or set motion = \"rotate\"";
        for (const char* k : {"axis_point", "axis_direction", "angular_velocity", "rpm", "spin_up_time"})
            r.reject(k, "applies only to motion = \"rotate\"", fix);
    }
    if (m.motion != Motion::translate)
        r.reject("velocity", "applies only to motion = \"translate\"", "remove it, or set motion = \"translate\"");
    if (m.motion == Motion::fixed)
        r.reject("start_time", "has no effect on a fixed mesh", "remove it, or give the mesh a motion");

    if (m.motion == Motion::rotate) {
        m.axis_point = r.vec3("axis_point").value_or(m.axis_point);
        m.axis_direction = r.vec3("axis_direction").value_or(m.axis_direction);
        r.check(norm(m.axis_direction) > 0.0, "axis_direction", "axis_direction must not be the zero vector",
                "e.g. axis_direction = [1, 0, 0]");
        m.axis_direction = normalized(m.axis_direction);
        const bool has_omega = r.has("angular_velocity"), has_rpm = r.has("rpm");
        if (has_omega && has_rpm)
            r.fail("rpm", "give either angular_velocity (rad/s) or rpm (revolutions per minute), not both",
                   "remove one of them");
        if (!has_omega && !has_rpm)
            r.fail_here("motion = \"rotate\" needs a speed", "add angular_velocity = <rad/s> or rpm = <rev/min>");
        // ω = 2π n / 60 for n revolutions per minute.
        m.angular_velocity = has_omega ? *r.number("angular_velocity") : *r.number("rpm") * 2.0 * pi / 60.0;
        m.spin_up_time = r.number("spin_up_time", 0.0);
        r.check(std::isfinite(m.spin_up_time) && m.spin_up_time >= 0.0, "spin_up_time",
                "spin_up_time must be >= 0 s" + got(m.spin_up_time), "e.g. spin_up_time = 0.1 (0: full speed at once)");
    }
    if (m.motion == Motion::translate) m.velocity = r.required_vec3("velocity", "velocity = [vx, vy, vz] (m/s)");
    m.start_time = r.number("start_time", m.start_time);
    r.check(m.start_time >= 0.0, "start_time", "start_time must be >= 0 s" + got(m.start_time), "e.g. start_time = 0");
}

/// The wall-stress bins along the axis (none unless stress_axial_bins > 0).
void read_stress_bins(const TableReader& r, MeshWallSpec& m) {
    using Motion = MeshWallSpec::Motion;
    const std::uint64_t axial = r.count("stress_axial_bins").value_or(0);
    if (axial == 0) {
        for (const char* k : {"stress_angular_bins", "stress_axial_min", "stress_axial_max", "stress_axis_point",
                              "stress_axis_direction"})
            r.reject(k, "applies only with stress_axial_bins > 0", "add stress_axial_bins = <bins along the axis>");
    } else {
        r.check(axial <= 100000, "stress_axial_bins", "too many bins", "use at most 100000 bins");
        m.stress_axial_bins = static_cast<std::uint32_t>(axial);
        const std::uint64_t angular = r.count("stress_angular_bins").value_or(1);
        r.check(angular >= 1 && angular <= 10000, "stress_angular_bins", "needs 1 to 10000 bins", "e.g. 8");
        m.stress_angular_bins = static_cast<std::uint32_t>(angular);
        m.stress_axial_min = r.required_number("stress_axial_min", "stress_axial_min = <m along the axis>");
        m.stress_axial_max = r.required_number("stress_axial_max", "stress_axial_max = <m along the axis>");
        r.check(m.stress_axial_max > m.stress_axial_min, "stress_axial_max",
                "needs stress_axial_max > stress_axial_min", "give the axial range in m");
        m.stress_axis_point = r.vec3("stress_axis_point").value_or(m.motion == Motion::rotate ? m.axis_point : Vec3{});
        m.stress_axis_direction =
            r.vec3("stress_axis_direction").value_or(m.motion == Motion::rotate ? m.axis_direction : Vec3{1, 0, 0});
        r.check(norm(m.stress_axis_direction) > 0, "stress_axis_direction", "must not be zero", "e.g. [1, 0, 0]");
    }
}

}  // namespace

std::vector<MeshWallSpec> read_meshes(const TableReader& root, const MaterialNames& materials,
                                      const std::filesystem::path& base_dir) {
    std::vector<MeshWallSpec> out;
    for (const TableReader& r : root.tables("mesh", "mesh")) {
        MeshWallSpec m;
        m.where = r.where();
        m.name = r.string("name").value_or("mesh" + std::to_string(out.size()));
        r.check(!m.name.empty(), "name", "the mesh name is empty", "e.g. name = \"screw\"");
        for (const auto& p : out)
            r.check(p.name != m.name, "name", "mesh name '" + m.name + "' is used twice (first at " + p.where.str() + ")",
                    "give each [[mesh]] a unique name");

        read_source(r, m, base_dir);
        m.material = read_material_name(r, "material", materials);
        read_motion(r, m);
        read_stress_bins(r, m);
        out.push_back(m);
    }
    return out;
}

}  // namespace screwdem::scene::detail
