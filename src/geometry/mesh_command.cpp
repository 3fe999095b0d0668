/// \file
/// `screwdem mesh ...`: key=value settings → parameters → generator → file + summary.

#include "screwdem/geometry/mesh_command.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <functional>

#include "screwdem/core/error.hpp"
#include "screwdem/core/suggest.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/mesh_io.hpp"
#include "screwdem/geometry/screw.hpp"

namespace screwdem::geometry {
namespace {

struct BadValue {
    std::string message;
};

double parse_double(const std::string& s) {
    char* end = nullptr;
    const double v = std::strtod(s.c_str(), &end);
    if (s.empty() || *end != '\0' || !std::isfinite(v)) throw BadValue{"expected a number, got '" + s + "'"};
    return v;
}
/// Largest integer parameter: counts of segments (a mesh of 10^6 segments per direction is
/// already beyond any wall a run can use) and starts.
constexpr long long max_integer_parameter = 1000000;
int parse_int(const std::string& s) {
    long long v = 0;
    const auto r = std::from_chars(s.data(), s.data() + s.size(), v);
    if (s.empty() || r.ptr != s.data() + s.size() || (r.ec != std::errc() && r.ec != std::errc::result_out_of_range))
        throw BadValue{"expected an integer, got '" + s + "'"};
    // Checked before narrowing: an int would wrap (segments = 4294967344 became 48).
    if (r.ec == std::errc::result_out_of_range || v < 0 || v > max_integer_parameter)
        throw BadValue{"integer " + s + " is out of range: valid values are 0 to " +
                       std::to_string(max_integer_parameter)};
    return static_cast<int>(v);
}
bool parse_bool(const std::string& s) {
    if (s == "true" || s == "1" || s == "yes" || s == "on") return true;
    if (s == "false" || s == "0" || s == "no" || s == "off") return false;
    throw BadValue{"expected true or false, got '" + s + "'"};
}
template <class E>
E parse_enum(const std::string& s, const std::vector<std::pair<std::string, E>>& names) {
    std::string valid;
    for (const auto& [n, e] : names) {
        if (n == s) return e;
        valid += (valid.empty() ? "" : ", ") + n;
    }
    throw BadValue{"expected one of " + valid + ", got '" + s + "'"};
}
const std::vector<std::pair<std::string, HopperShape>> shapes{{"none", HopperShape::none},
                                                              {"conical", HopperShape::conical},
                                                              {"wedge", HopperShape::wedge}};
const std::vector<std::pair<std::string, SlotSide>> sides{{"none", SlotSide::none},
                                                          {"top", SlotSide::top},
                                                          {"bottom", SlotSide::bottom}};

/// One settable key: its name, SI unit, default as text, meaning, and how to apply a value. The
/// table of a part is the only list of its parameters: --help prints it, apply_settings checks
/// against it.
struct Key {
    std::string name, unit, default_value, doc;
    std::function<void(const std::string&)> set;
};

std::string num(double v) {
    char b[32];
    std::snprintf(b, sizeof b, "%.6g", v);
    return b;
}
Key real(const std::string& n, double& t, const std::string& unit, const std::string& doc) {
    return {n, unit, num(t), doc, [&t](const std::string& s) { t = parse_double(s); }};
}
Key integer(const std::string& n, int& t, const std::string& doc) {
    return {n, "1", std::to_string(t), doc, [&t](const std::string& s) { t = parse_int(s); }};
}
Key boolean(const std::string& n, bool& t, const std::string& doc) {
    return {n, "-", t ? "true" : "false", doc, [&t](const std::string& s) { t = parse_bool(s); }};
}
template <class E>
Key choice(const std::string& n, E& t, const std::vector<std::pair<std::string, E>>& names, const std::string& doc) {
    std::string current, words;
    for (const auto& [w, e] : names) {
        if (e == t) current = w;
        words += (words.empty() ? "" : "|") + w;
    }
    return {n, words, current, doc, [&t, &names](const std::string& s) { t = parse_enum(s, names); }};
}

/// All the parameter blocks a part may set, with the key table bound to them.
struct Settings {
    ScrewParams screw;
    BarrelParams barrel;
    HopperParams hopper;
    bool ascii = false;
    std::vector<Key> keys;

    explicit Settings(const std::string& part) {
        if (part == "screw") {
            ScrewParams& p = screw;
            keys = {real("x0", p.x0, "m", "axial position of the shaft start"),
                    real("shaft_radius", p.shaft_radius, "m", "shaft radius R_s"),
                    real("shaft_length", p.shaft_length, "m", "shaft length"),
                    real("flight_radius", p.flight_radius, "m", "outer flight radius R_f"),
                    real("pitch", p.pitch, "m", "pitch at the flight start"),
                    real("pitch_end", p.pitch_end, "m", "pitch at the flight end, linear in turns; 0 = constant"),
                    real("flight_thickness", p.flight_thickness, "m", "flight thickness along the axis"),
                    real("turns", p.turns, "1", "flight length in turns"),
                    integer("starts", p.starts, "1 single, 2 double start"),
                    real("flight_start", p.flight_start, "m", "x of the flight mid-surface start, relative to x0"),
                    real("phase", p.phase, "rad", "angle of the flight start from +y towards +z"),
                    integer("segments_per_turn", p.segments_per_turn, "flight segments per turn"),
                    integer("radial_segments", p.radial_segments, "flight segments from R_s to R_f"),
                    integer("shaft_segments", p.shaft_segments, "segments around the shaft"),
                    integer("shaft_axial_segments", p.shaft_axial_segments, "segments along the shaft")};
        } else if (part == "barrel") {
            BarrelParams& b = barrel;
            HopperParams& h = b.inlet;
            keys = {real("x0", b.x0, "m", "inlet end of the barrel"),
                    real("radius", b.radius, "m", "inner radius R_b"),
                    real("length", b.length, "m", "length"),
                    boolean("closed_start", b.closed_start, "end cap at x0"),
                    boolean("closed_end", b.closed_end, "end cap at x0 + length"),
                    choice("slot", b.slot, sides, "exit slot at the outlet end"),
                    real("slot_length", b.slot_length, "m", "axial slot length"),
                    real("slot_offset", b.slot_offset, "m", "distance of the slot from the outlet end"),
                    real("slot_angle", b.slot_angle, "rad", "angular slot width"),
                    integer("segments", b.segments, "segments around"),
                    real("max_axial_cell", b.max_axial_cell, "m", "largest axial cell"),
                    choice("inlet", h.shape, shapes, "opening for a hopper"),
                    real("inlet_x", h.x_center, "m", "axial centre of the inlet"),
                    real("inlet_radius", h.bottom_radius, "m", "conical inlet radius"),
                    real("inlet_length", h.bottom_length, "m", "wedge inlet axial length"),
                    real("inlet_width", h.bottom_width, "m", "wedge inlet width in y"),
                    integer("inlet_segments", h.segments, "segments of the inlet outline (as the hopper's)")};
        } else if (part == "hopper") {
            HopperParams& h = hopper;
            keys = {choice("shape", h.shape, shapes, "hopper shape (none is not a hopper)"),
                    real("barrel_radius", h.barrel_radius, "m", "radius of the barrel below"),
                    real("x_center", h.x_center, "m", "axial position of the hopper centre"),
                    real("bottom_radius", h.bottom_radius, "m", "conical: bottom opening radius"),
                    real("bottom_length", h.bottom_length, "m", "wedge: axial length of the opening"),
                    real("bottom_width", h.bottom_width, "m", "wedge: width (y) of the opening"),
                    real("neck_height", h.neck_height, "m", "vertical neck above the barrel top"),
                    real("height", h.height, "m", "height of the sloped walls"),
                    real("wall_angle", h.wall_angle, "rad", "wall inclination from the vertical"),
                    integer("segments", h.segments, "segments around (conical) or across (wedge)"),
                    integer("height_segments", h.height_segments, "segments up the walls")};
        }
        if (!keys.empty()) keys.push_back(boolean("ascii", ascii, "write ASCII instead of binary STL"));
    }
};

}  // namespace

std::vector<MeshParameterInfo> mesh_parameters(const std::string& part) {
    Settings s(part);
    std::vector<MeshParameterInfo> out;
    for (const Key& k : s.keys) out.push_back({k.name, k.unit, k.default_value, k.doc});
    return out;
}

std::string mesh_parameter_help(const std::string& part) {
    const std::vector<MeshParameterInfo> keys = mesh_parameters(part);
    std::size_t wn = 3, wu = 4, wd = 7;
    for (const auto& k : keys) {
        wn = std::max(wn, k.key.size());
        wu = std::max(wu, k.unit.size());
        wd = std::max(wd, k.default_value.size());
    }
    auto row = [&](const std::string& a, const std::string& b, const std::string& c, const std::string& d) {
        std::string line = "  " + a + std::string(wn - a.size() + 2, ' ') + b + std::string(wu - b.size() + 2, ' ') +
                           c + std::string(wd - c.size() + 2, ' ') + d + "\n";
        return line;
    };
    std::string out = "Parameters of `screwdem mesh " + part + "` (--set key=value, SI units):\n";
    out += row("key", "unit", "default", "meaning");
    for (const auto& k : keys) out += row(k.key, k.unit, k.default_value, k.description);
    return out;
}

namespace {

/// Applies key=value settings to s; throws InputError (at `where`) naming the key and the fix.
void apply_settings(Settings& s, const std::string& part, const std::vector<std::pair<std::string, std::string>>& sets,
                    const SourceLocation& where) {
    if (s.keys.empty())
        throw InputError(where, "part", "unknown mesh part '" + part + "'", "use one of screw, barrel, hopper");
    for (const auto& kv : sets) {
        // Named references, not a structured binding: lambdas may capture these (clang < 16 cannot
        // capture structured bindings).
        const std::string& key = kv.first;
        const std::string& value = kv.second;
        auto it = std::find_if(s.keys.begin(), s.keys.end(), [&](const Key& k) { return k.name == key; });
        if (it == s.keys.end()) {
            std::vector<std::string> names;
            for (const Key& k : s.keys) names.push_back(k.name);
            std::string fix;
            if (const auto best = core::closest_match(key, names)) fix = "did you mean '" + *best + "'? ";
            fix += "valid keys:";
            for (const Key& k : s.keys) fix += " " + k.name;
            throw InputError(where, key, "unknown key '" + key + "' for mesh " + part, fix);
        }
        try {
            it->set(value);
        } catch (const BadValue& e) {
            throw InputError(where, key, key + "=" + value + ": " + e.message, it->name + ": " + it->doc);
        }
    }
}

GeneratedMesh generate_from(Settings& s, const std::string& part) {
    if (part == "screw") return generate_screw(s.screw);
    if (part == "barrel") {
        s.barrel.inlet.barrel_radius = s.barrel.radius;
        return generate_barrel(s.barrel);
    }
    return generate_hopper(s.hopper);
}

}  // namespace

GeneratedMesh generate_part(const std::string& part, const std::vector<std::pair<std::string, std::string>>& sets,
                            const SourceLocation& where) {
    Settings s(part);
    apply_settings(s, part, sets, where);
    GeneratedMesh g = generate_from(s, part);
    g.mesh.name = part;
    return g;
}

ScrewParams screw_parameters(const std::vector<std::pair<std::string, std::string>>& sets, const SourceLocation& where) {
    Settings s("screw");
    apply_settings(s, "screw", sets, where);
    return s.screw;
}

BarrelParams barrel_parameters(const std::vector<std::pair<std::string, std::string>>& sets, const SourceLocation& where) {
    Settings s("barrel");
    apply_settings(s, "barrel", sets, where);
    s.barrel.inlet.barrel_radius = s.barrel.radius;
    return s.barrel;
}

int run_mesh_command(const std::string& part, const std::vector<std::pair<std::string, std::string>>& sets,
                     const std::string& out_file, std::ostream& out, std::ostream& err) {
    if (out_file.empty()) {
        err << "error: no output file\n  fix: add --out FILE (.stl, .off, .obj or .ply)\n";
        return 2;
    }
    try {
        Settings s(part);
        apply_settings(s, part, sets, {"--set"});
        const MeshFormat format = format_from_path(out_file, s.ascii);
        const GeneratedMesh g = generate_from(s, part);
        write_mesh(out_file, g.mesh, format);
        char line[256];
        out << "mesh " << part << " -> " << out_file << "\n";
        std::snprintf(line, sizeof line, "  triangles %zu  vertices %zu  closed %s\n", g.mesh.triangles.size(),
                      g.mesh.vertices.size(), g.closed ? "yes" : "no");
        out << line;
        if (part != "hopper") {
            std::snprintf(line, sizeof line, "  signed volume %.9g m^3  (exact %.9g m^3, relative error %.3e)%s\n",
                          g.mesh_volume, g.exact_volume, (g.mesh_volume - g.exact_volume) / std::abs(g.exact_volume),
                          g.closed ? "" : "  [mesh not closed: volume not meaningful]");
            out << line;
        }
        std::snprintf(line, sizeof line, "  max deviation from exact surface %.3e m  (chord sagitta %.3e m)\n",
                      g.max_deviation, g.chord_sagitta);
        out << line;
    } catch (const InputError& e) {
        err << e.what() << "\n";
        return 2;
    }
    return 0;
}

}  // namespace screwdem::geometry
