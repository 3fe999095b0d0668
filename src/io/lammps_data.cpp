#include <algorithm>
#include <cctype>
#include <charconv>
#include <sstream>
#include <unordered_map>

#include "screwdem/core/error.hpp"
#include "screwdem/io/line_reader.hpp"
#include "screwdem/io/particle_import.hpp"

namespace screwdem::io {

namespace {

std::vector<std::string> split_ws(const std::string& s) {
    std::vector<std::string> out;
    std::istringstream ss(s);
    std::string t;
    while (ss >> t) out.push_back(t);
    return out;
}

std::string strip_comment(const std::string& s) {
    const auto k = s.find('#');
    return k == std::string::npos ? s : s.substr(0, k);
}

template <class T>
bool parse_number(const std::string& tok, T& out) {
    const char* b = tok.data();
    const char* e = b + tok.size();
    if constexpr (std::is_floating_point_v<T>) {
        auto r = std::from_chars(b, e, out, std::chars_format::general);
        return r.ec == std::errc() && r.ptr == e;
    } else {
        auto r = std::from_chars(b, e, out);
        return r.ec == std::errc() && r.ptr == e;
    }
}

bool is_section_line(const std::vector<std::string>& t) {
    const char c = t.front().front();
    return std::isalpha(static_cast<unsigned char>(c)) != 0;
}

class Parser {
public:
    explicit Parser(const std::string& path) : in_(path) { out_.source = path; }

    ImportedParticles run() {
        std::string line;
        // Line 1 of a LAMMPS data file is a free-text title.
        if (!in_.next(line)) fail(1, "empty file", "pass a LAMMPS/LIGGGHTS data file (write_data output)");
        std::string section;
        while (in_.next(line)) {
            const auto tok = split_ws(strip_comment(line));
            if (tok.empty()) continue;
            if (is_section_line(tok)) {
                section = tok[0];
                if (section == "Atoms") start_atoms(line);
                else if (section == "Velocities") start_velocities();
                continue;
            }
            if (section.empty()) header_line(tok);
            else if (section == "Atoms") atom_line(tok);
            else if (section == "Velocities") velocity_line(tok);
            // Lines of other sections (Masses, Bonds, ...) are skipped.
        }
        finish();
        return std::move(out_);
    }

private:
    [[noreturn]] void fail(int line, const std::string& what, const std::string& fix = {}) const {
        throw InputError({in_.path(), line, 0}, "", what, fix);
    }
    [[noreturn]] void fail(const std::string& what, const std::string& fix = {}) const {
        fail(in_.line_number(), what, fix);
    }

    void header_line(const std::vector<std::string>& t) {
        auto num = [&](std::size_t i) {
            double v;
            if (!parse_number(t[i], v)) fail("bad number '" + t[i] + "' in header");
            return v;
        };
        if (t.size() == 2 && t[1] == "atoms") {
            if (!parse_number(t[0], declared_atoms_)) fail("bad atom count '" + t[0] + "'");
            have_count_ = true;
        } else if (t.size() == 4 && t[3].size() == 3 && t[3][1] == 'h' && t[3][2] == 'i' &&
                   t[2] == std::string(1, t[3][0]) + "lo") {
            const int axis = t[2] == "xlo" ? 0 : t[2] == "ylo" ? 1 : t[2] == "zlo" ? 2 : -1;
            if (axis < 0) fail("unknown bounds line '" + t[2] + " " + t[3] + "'");
            out_.box_lo[axis] = num(0);
            out_.box_hi[axis] = num(1);
            if (!(out_.box_hi[axis] > out_.box_lo[axis])) fail(t[2] + " must be smaller than " + t[3]);
            bounds_seen_ |= 1 << axis;
        } else if (t.size() == 6 && t[3] == "xy" && t[4] == "xz" && t[5] == "yz") {
            fail("triclinic boxes are not supported", "write the data file from an orthogonal box");
        }
        // Other header lines (atom types, bonds, extra/atom ...) carry nothing we use.
    }

    void start_atoms(const std::string& line) {
        if (atoms_started_) fail("second 'Atoms' section");
        atoms_started_ = true;
        const auto k = line.find('#');
        if (k != std::string::npos) {
            const auto hint = split_ws(line.substr(k + 1));
            if (!hint.empty() && hint[0] != "granular" && hint[0] != "sphere")
                fail("atom style '" + hint[0] + "' is not supported",
                     "write the file with atom_style granular (LIGGGHTS) or sphere (LAMMPS)");
        }
        if (have_count_) out_.particles.reserve(declared_atoms_);
    }

    void start_velocities() {
        if (!atoms_started_) fail("'Velocities' section before 'Atoms'", "put the Atoms section first");
        if (velocities_started_) fail("second 'Velocities' section");
        velocities_started_ = true;
        out_.has_velocities = out_.has_angular_velocities = true;
        index_.reserve(out_.particles.size());
        for (std::size_t i = 0; i < out_.particles.size(); ++i) index_[out_.particles[i].id] = i;
        seen_velocity_.assign(out_.particles.size(), false);
    }

    void atom_line(const std::vector<std::string>& t) {
        if (t.size() != 7 && t.size() != 10)
            fail("Atoms line has " + std::to_string(t.size()) + " fields, expected 7 or 10",
                 "granular atom lines are: id type diameter density x y z [ix iy iz]");
        ImportedParticle p;
        double d = 0;
        if (!parse_number(t[0], p.id)) fail("bad atom id '" + t[0] + "'");
        if (!parse_number(t[1], p.type)) fail("bad atom type '" + t[1] + "'");
        if (!parse_number(t[2], d) || !(d > 0)) fail("bad diameter '" + t[2] + "' (must be a positive number)");
        if (!parse_number(t[3], p.density) || !(p.density > 0)) fail("bad density '" + t[3] + "' (must be positive)");
        for (int a = 0; a < 3; ++a)
            if (!parse_number(t[4 + a], p.position[a])) fail("bad coordinate '" + t[4 + a] + "'");
        if (t.size() == 10)
            for (int a = 0; a < 3; ++a)
                if (!parse_number(t[7 + a], p.image[static_cast<std::size_t>(a)]))
                    fail("bad image flag '" + t[7 + a] + "'");
        p.radius = 0.5 * d;
        out_.particles.push_back(p);
    }

    void velocity_line(const std::vector<std::string>& t) {
        if (t.size() != 7)
            fail("Velocities line has " + std::to_string(t.size()) + " fields, expected 7",
                 "granular velocity lines are: id vx vy vz wx wy wz");
        std::uint64_t id;
        if (!parse_number(t[0], id)) fail("bad atom id '" + t[0] + "'");
        const auto it = index_.find(id);
        if (it == index_.end()) fail("velocity for atom id " + t[0] + " which is not in the Atoms section");
        if (seen_velocity_[it->second]) fail("second velocity line for atom id " + t[0]);
        seen_velocity_[it->second] = true;
        ImportedParticle& p = out_.particles[it->second];
        for (int a = 0; a < 3; ++a) {
            if (!parse_number(t[1 + a], p.velocity[a])) fail("bad velocity '" + t[1 + a] + "'");
            if (!parse_number(t[4 + a], p.angular_velocity[a])) fail("bad angular velocity '" + t[4 + a] + "'");
        }
    }

    void finish() {
        const int end = in_.line_number();
        if (!atoms_started_) fail(end, "no 'Atoms' section", "the file must contain an Atoms section (write_data)");
        if (!have_count_) fail(end, "header has no 'N atoms' line");
        if (out_.particles.size() != declared_atoms_)
            fail(end, "header declares " + std::to_string(declared_atoms_) + " atoms, Atoms section has " +
                          std::to_string(out_.particles.size()));
        if (bounds_seen_ != 7) fail(end, "header lacks one of the 'xlo xhi', 'ylo yhi', 'zlo zhi' lines");
        if (velocities_started_) {
            const auto missing = std::count(seen_velocity_.begin(), seen_velocity_.end(), false);
            if (missing > 0) fail(end, std::to_string(missing) + " atoms have no line in the Velocities section");
        }
        // Duplicate ids would break contact history and restarts.
        std::vector<std::uint64_t> ids;
        ids.reserve(out_.particles.size());
        for (const auto& p : out_.particles) ids.push_back(p.id);
        std::sort(ids.begin(), ids.end());
        const auto dup = std::adjacent_find(ids.begin(), ids.end());
        if (dup != ids.end()) fail(end, "atom id " + std::to_string(*dup) + " appears twice in the Atoms section");
        out_.has_box = true;
        out_.has_density = out_.has_ids = out_.has_types = true;
    }

    LineReader in_;
    ImportedParticles out_;
    std::size_t declared_atoms_ = 0;
    bool have_count_ = false, atoms_started_ = false, velocities_started_ = false;
    int bounds_seen_ = 0;
    std::unordered_map<std::uint64_t, std::size_t> index_;
    std::vector<bool> seen_velocity_;
};

}  // namespace

ImportedParticles read_lammps_data(const std::string& path) { return Parser(path).run(); }

ImportedParticles read_particle_file(const std::string& path, const std::string& format) {
    if (format == "lammps-data") return read_lammps_data(path);
    if (format == "csv") return read_particle_csv(path);
    if (format != "auto")
        throw InputError({path, 0, 0}, "format", "unknown particle file format '" + format + "'",
                         "use \"lammps-data\", \"csv\" or \"auto\"");
    const auto ends_with = [&](const std::string& s) {
        return path.size() >= s.size() && path.compare(path.size() - s.size(), s.size(), s) == 0;
    };
    return ends_with(".csv") || ends_with(".csv.gz") ? read_particle_csv(path) : read_lammps_data(path);
}

}  // namespace screwdem::io
