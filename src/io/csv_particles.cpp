#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>

#include "screwdem/core/error.hpp"
#include "screwdem/io/line_reader.hpp"
#include "screwdem/io/particle_import.hpp"

namespace screwdem::io {

namespace {

/// One field of a CSV line with its 1-based starting column.
struct Field {
    std::string text;
    int column;
};

std::vector<Field> split_csv(const std::string& line) {
    std::vector<Field> out;
    std::size_t start = 0;
    while (true) {
        const std::size_t comma = line.find(',', start);
        const std::size_t stop = comma == std::string::npos ? line.size() : comma;
        std::size_t b = start, e = stop;
        while (b < e && std::isspace(static_cast<unsigned char>(line[b]))) ++b;
        while (e > b && std::isspace(static_cast<unsigned char>(line[e - 1]))) --e;
        out.push_back({line.substr(b, e - b), static_cast<int>(b + 1)});
        if (comma == std::string::npos) return out;
        start = comma + 1;
    }
}

bool blank_or_comment(const std::string& line) {
    for (const char c : line) {
        if (c == '#') return true;
        if (!std::isspace(static_cast<unsigned char>(c))) return false;
    }
    return true;
}

enum Column { x, y, z, radius, diameter, vx, vy, vz, wx, wy, wz, density, material, id, n_columns };
constexpr const char* column_names[n_columns] = {"x",  "y",  "z",  "radius", "diameter", "vx",       "vy",
                                                 "vz", "wx", "wy", "wz",     "density",  "material", "id"};

std::string known_columns() {
    std::string s;
    for (int i = 0; i < n_columns; ++i) s += (i ? ", " : "") + std::string(column_names[i]);
    return s + " (type = material)";
}

/// The header line: the column of each field (`slot`) and the field of each column (`where`, -1
/// when absent).
struct Header {
    std::vector<int> slot;
    std::array<int, n_columns> where;
    int line = 0;
};

/// The first line that is not blank or a comment, checked: known columns, none twice, x, y, z and
/// one of radius and diameter.
Header read_header(LineReader& in, const std::string& path) {
    Header h;
    h.where.fill(-1);
    std::string line;
    while (in.next(line)) {
        if (blank_or_comment(line)) continue;
        for (const Field& f : split_csv(line)) {
            std::string name;
            for (const char c : f.text) name += static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
            if (name == "type") name = "material";
            int k = -1;
            for (int i = 0; i < n_columns; ++i)
                if (name == column_names[i]) k = i;
            if (k < 0)
                throw InputError({path, in.line_number(), f.column}, "", "unknown CSV column '" + f.text + "'",
                                 "known columns: " + known_columns());
            if (h.where[k] >= 0)
                throw InputError({path, in.line_number(), f.column}, "", "column '" + f.text + "' appears twice");
            h.where[k] = static_cast<int>(h.slot.size());
            h.slot.push_back(k);
        }
        break;
    }
    h.line = in.line_number();
    if (h.slot.empty())
        throw InputError({path, h.line, 0}, "", "CSV file has no header line", "first line: x,y,z,radius,...");
    for (int k : {x, y, z})
        if (h.where[k] < 0)
            throw InputError({path, h.line, 0}, "", std::string("CSV header lacks column '") + column_names[k] + "'",
                             "the header must name x, y, z and radius (or diameter)");
    if ((h.where[radius] < 0) == (h.where[diameter] < 0))
        throw InputError({path, h.line, 0}, "", "CSV header must have exactly one of 'radius' and 'diameter'");
    return h;
}

/// The values of one data line into `value` (by column) and the integer columns into `p`.
void read_fields(const std::vector<Field>& fields, const Header& h, const SourceLocation& at,
                 std::vector<double>& value, ImportedParticle& p) {
    for (std::size_t i = 0; i < fields.size(); ++i) {
        const Field& f = fields[i];
        const int k = h.slot[i];
        const char* b = f.text.data();
        const char* e = b + f.text.size();
        if (k == id || k == material) {
            std::uint64_t u = 0;
            const auto r = std::from_chars(b, e, u);
            if (r.ec != std::errc() || r.ptr != e || (k == material && u > 0xffffffffu))
                throw InputError({at.file, at.line, f.column}, column_names[k],
                                 "'" + f.text + "' is not a non-negative integer");
            if (k == id) p.id = u;
            else p.type = static_cast<std::uint32_t>(u);
            continue;
        }
        double v = 0;
        const auto r = std::from_chars(b, e, v, std::chars_format::general);
        if (r.ec != std::errc() || r.ptr != e || !std::isfinite(v))
            throw InputError({at.file, at.line, f.column}, column_names[k], "'" + f.text + "' is not a finite number");
        value[static_cast<std::size_t>(k)] = v;
    }
}

}  // namespace

ImportedParticles read_particle_csv(const std::string& path) {
    LineReader in(path);
    ImportedParticles out;
    out.source = path;
    const Header h = read_header(in, path);
    const auto& where = h.where;
    out.has_velocities = where[vx] >= 0 || where[vy] >= 0 || where[vz] >= 0;
    out.has_angular_velocities = where[wx] >= 0 || where[wy] >= 0 || where[wz] >= 0;
    out.has_density = where[density] >= 0;
    out.has_types = where[material] >= 0;
    out.has_ids = where[id] >= 0;

    std::string line;
    std::vector<double> value(n_columns);
    while (in.next(line)) {
        if (blank_or_comment(line)) continue;
        const auto fields = split_csv(line);
        if (fields.size() != h.slot.size())
            throw InputError({path, in.line_number(), 0}, "",
                             "line has " + std::to_string(fields.size()) + " fields, header has " +
                                 std::to_string(h.slot.size()));
        ImportedParticle p;
        p.id = out.particles.size() + 1;
        read_fields(fields, h, {path, in.line_number(), 0}, value, p);
        for (int a = 0; a < 3; ++a) {
            p.position[a] = where[x + a] >= 0 ? value[static_cast<std::size_t>(x + a)] : 0.0;
            p.velocity[a] = where[vx + a] >= 0 ? value[static_cast<std::size_t>(vx + a)] : 0.0;
            p.angular_velocity[a] = where[wx + a] >= 0 ? value[static_cast<std::size_t>(wx + a)] : 0.0;
        }
        p.radius = where[radius] >= 0 ? value[radius] : 0.5 * value[diameter];
        if (!(p.radius > 0))
            throw InputError({path, in.line_number(),
                              fields[static_cast<std::size_t>(std::max(where[radius], where[diameter]))].column},
                             "", "radius must be positive");
        if (out.has_density) {
            p.density = value[density];
            if (!(p.density > 0))
                throw InputError({path, in.line_number(), fields[static_cast<std::size_t>(where[density])].column}, "",
                                 "density must be positive");
        }
        out.particles.push_back(p);
    }
    return out;
}

}  // namespace screwdem::io
