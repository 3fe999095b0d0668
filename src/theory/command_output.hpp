#pragma once
// Output helpers shared by the `screwdem theory` commands (theory_cli.cpp, screw_command.cpp):
// key=value scalars, CSV files and comma-separated number lists. Private to src/theory.
#include "screwdem/theory/critical_state.hpp"
#include "screwdem/theory/parameter_table.hpp"

#include <fstream>
#include <initializer_list>
#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace screwdem::theory {

/// Prints `key=value` with 10 significant digits.
void kv(std::ostream& out, const std::string& key, double value);
/// Prints each pair as `key=value`, in order.
void kv(std::ostream& out, std::initializer_list<std::pair<const char*, double>> pairs);
/// Opens a CSV for writing with 12 significant digits; an InputError naming `key` (the option
/// --out for key "out", else --set) if it cannot be opened.
std::ofstream open_csv(const std::string& path, const std::string& key);
/// Parses comma-separated numbers, each > 0 (or >= 0 with allow_zero); an InputError naming
/// `key`, saying the word "is not <what>" and giving `fix`, otherwise.
std::vector<double> parse_number_list(const std::string& text, const std::string& key, bool allow_zero,
                                      const std::string& what, const std::string& fix);

/// Binds d_p (described as `dp_text`), ell_over_dp and the keys of Pi(phi) (seed eq. 4.1: alpha,
/// phi_min, phi_max, n1, n2): the material of the non-local model.
void bind_material(ParameterTable& table, double& d_p, double& ell_over_dp, CriticalStateLaw& law,
                   const std::string& dp_text);

}  // namespace screwdem::theory
