#pragma once
/// \file
/// Back end of `screwdem mesh screw|barrel|hopper --set key=value ... --out FILE`.

#include <ostream>
#include <string>
#include <utility>
#include <vector>

#include "screwdem/core/error.hpp"
#include "screwdem/geometry/barrel.hpp"
#include "screwdem/geometry/generated_mesh.hpp"
#include "screwdem/geometry/screw.hpp"

namespace screwdem::geometry {

/// Applies key=value settings (SI units: m, rad) to the part's parameters, generates it, writes
/// FILE (.stl binary, .off, .obj, .ply; ascii=true for ASCII STL) and prints triangle count, volume and
/// deviation from the exact surface to `out`. Returns 0 on success, 2 on bad input (unknown key
/// with a did-you-mean and the valid keys, bad value, invalid geometry), messages on `err`.
int run_mesh_command(const std::string& part, const std::vector<std::pair<std::string, std::string>>& sets,
                     const std::string& out_file, std::ostream& out, std::ostream& err);

/// Generates `part` ("screw", "barrel", "hopper") with key=value settings (SI units) as a case's
/// [[mesh]] generator block does; throws InputError at `where` for an unknown key or bad value.
GeneratedMesh generate_part(const std::string& part, const std::vector<std::pair<std::string, std::string>>& sets,
                            const SourceLocation& where);

/// The screw parameters of a [[mesh]] generator block (defaults + key=value settings); throws
/// InputError at `where` as generate_part does.
ScrewParams screw_parameters(const std::vector<std::pair<std::string, std::string>>& sets, const SourceLocation& where);

/// The barrel parameters of a [[mesh]] generator block (inlet.barrel_radius = radius, as generated).
BarrelParams barrel_parameters(const std::vector<std::pair<std::string, std::string>>& sets, const SourceLocation& where);

/// One generator parameter of a mesh part, as `screwdem mesh PART --help` lists it.
struct MeshParameterInfo {
    std::string key;            ///< name used in --set key=value and in a [[mesh]] generator block
    std::string unit;           ///< SI unit, "1" for counts, "-" for flags, or the accepted words a|b|c
    std::string default_value;  ///< default, as text
    std::string description;    ///< one line
};

/// The parameters `part` accepts ("screw", "barrel", "hopper"; empty for another part), from the
/// same table that validates --set and [[mesh]] generator keys.
std::vector<MeshParameterInfo> mesh_parameters(const std::string& part);
/// mesh_parameters(part) as an aligned text table (key, unit, default, meaning) for --help.
std::string mesh_parameter_help(const std::string& part);

}  // namespace screwdem::geometry
