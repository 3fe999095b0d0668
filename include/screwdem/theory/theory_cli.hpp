#pragma once
/// \file
/// Command-line front of the theory module, free of any CLI library: the app module maps
/// `screwdem theory <which> [--set key=value]... [--out FILE.csv]` onto run_theory_command.
/// Commands: plug-flow, couette, couette-unsteady, plane-shear, janssen-fit. Key scalars are
/// printed as `key=value` lines on `out`; profiles go to a CSV whose header names each column with its unit.

#include <iosfwd>
#include <string>
#include <utility>
#include <vector>

namespace screwdem::theory {

/// One settable parameter of a theory command, for help texts.
struct TheoryParameterInfo {
    std::string key;            ///< name used in --set key=value
    std::string unit;           ///< SI unit or "-" or the accepted words
    std::string description;    ///< one line
    std::string default_value;  ///< default, as text
};

/// Names of the theory commands, in display order.
std::vector<std::string> theory_command_names();

/// Parameters of one command (empty for an unknown command).
std::vector<TheoryParameterInfo> theory_parameters(const std::string& which);

/// Runs one theory command. `sets` are applied in order to the command's parameter struct;
/// `out_csv` empty means no CSV. Returns 0 on success, 2 for input errors (unknown command or key,
/// with the valid keys and a did-you-mean suggestion on `err`; unparsable or inconsistent values;
/// unwritable CSV) and 1 when a solver fails to converge.
int run_theory_command(const std::string& which, const std::vector<std::pair<std::string, std::string>>& sets,
                       const std::string& out_csv, std::ostream& out, std::ostream& err);

}  // namespace screwdem::theory
