#pragma once
/// \file
/// The `screwdem theory screw` command: binds the screw-channel parameters (nonlocal_screw.hpp)
/// to `--set` keys and prints and writes its results. Dispatched from theory_cli.cpp.

#include "screwdem/theory/nonlocal_screw.hpp"
#include "screwdem/theory/parameter_table.hpp"

#include <iosfwd>
#include <string>

namespace screwdem::theory {

/// Parameters of the screw command: the model's plus an optional sweep over x = p / (2 R_b).
struct ScrewCommand {
    ScrewChannelParams p;    ///< model parameters
    std::string sweep_x;     ///< comma-separated x values; empty: no sweep
    std::string sweep_out;   ///< CSV of the sweep (feed ratio against x); empty: printed only
    std::string barrel_out;  ///< CSV of the barrel stress P(zeta); empty: none
};

/// Binds every key of the screw command.
void bind(ParameterTable& table, ScrewCommand& command);
/// Solves, prints key=value scalars on `out`, writes the node profiles to `csv` (if not empty).
int run(ScrewCommand& command, const std::string& csv, std::ostream& out);

}  // namespace screwdem::theory
