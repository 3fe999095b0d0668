#pragma once
/// \file Command-line interface: `screwdem run|check|mesh|theory ...`.
namespace screwdem::app {
/// Parses the command line, runs the chosen command, returns the process exit code
/// (0 success, 1 simulation failure, 2 bad input).
int main(int argc, char** argv);
}  // namespace screwdem::app
