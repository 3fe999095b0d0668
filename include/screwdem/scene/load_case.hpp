#pragma once
/// \file
/// Reading a TOML case file into a validated scene::Scene (keys, units and defaults:
/// docs/case-format.md). Every problem in the input — TOML syntax, unknown or misplaced key, wrong
/// type, missing required key, impossible value, inconsistent combination — is thrown as one
/// screwdem::InputError naming file:line:column (or the `--set` override), the key and the fix.

#include <optional>
#include <string>
#include <vector>

#include "screwdem/scene/scene.hpp"

namespace screwdem::scene {

/// Reads, overrides and validates the case file at `path`.
/// Each override is "key.path=value" as given to `--set`: the key path is dotted, entries of arrays
/// of tables are addressed by 0-based index (`insertion.0.count=5000`, `materials.1.density=2500`),
/// and the value is a TOML value (number, bool, array, inline table, quoted string) or, if it does
/// not parse as one, a bare string (`contact.normal=linear`). Overrides are applied to the TOML tree
/// before validation, so they are checked exactly like the file; errors in them name the `--set`.
/// Relative file paths inside the case ([[import]].file, [[mesh]].file) are resolved against the
/// directory of the case file; the Scene holds absolute paths.
Scene load_case(const std::string& path, const std::vector<std::string>& overrides = {});

/// As load_case(), from text; `virtual_name` is used in messages and as the base for relative paths.
Scene load_case_from_string(const std::string& text, const std::string& virtual_name,
                            const std::vector<std::string>& overrides = {});

/// The first key (in key order) in which two resolved case texts (case.toml as a run wrote it,
/// possibly followed by more tables) differ, as "key 'materials.0.density' is 2500.0 in <first_name>
/// and 2600.0 in <second_name>" (or "... is only in <first_name>"); nullopt when they agree. Keys that may change
/// between a run and its restart are skipped: title, time.end_time, [output], and the paths of
/// files (`*.file`: their contents are compared through hashes the caller appends).
/// Throws InputError when a text does not parse.
std::optional<std::string> first_case_difference(const std::string& first, const std::string& second,
                                                 const std::string& first_name = "the first case",
                                                 const std::string& second_name = "the second case");

/// The keys of a resolved case text that first_case_difference compares (every key but title,
/// time.end_time, [output] and the `*.file` paths) as "key = value" lines in key order: what a
/// restart may not change, and the text the case hash is taken of. Throws InputError when the
/// text does not parse.
std::string physics_text(const std::string& text);

/// Every key the loader accepts, as schema paths without indices ("domain.lo",
/// "materials.youngs_modulus", "insertion.size.radius", "mesh.parameters", top-level "title").
std::vector<std::string> accepted_keys();

}  // namespace screwdem::scene
