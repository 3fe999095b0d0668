#pragma once
/// \file
/// The accuracy section of `screwdem check`: the case's time step (dt / t_Rayleigh), Young's
/// modulus, Verlet skin and coarse-graining width looked up in the measured accuracy-cost table
/// (measure/accuracy_table.hpp; docs/data/accuracy_table.csv, compiled in), with the cheapest
/// measured setting of each knob that keeps every observable within a target error.

#include <optional>
#include <ostream>
#include <string>

#include "screwdem/measure/accuracy_table.hpp"
#include "screwdem/scene/scene.hpp"
#include "screwdem/sim/simulation.hpp"

namespace screwdem::sim {

/// The table compiled into the program (parsed once).
const measure::AccuracyTable& measured_accuracy_table();

/// Whether `case_path` (as the user gave it) names the case `measured_path` (relative to the
/// repository): the same file name with the same parent folders as far as both go.
bool is_measured_case(const std::string& case_path, const std::string& measured_path);

/// The case's value of each knob of the table: "dt" = dt / t_R, "E" = the smallest Young's
/// modulus of its materials [Pa], "skin" = skin / mean diameter, "cg" = the widest [[cg]] width /
/// mean diameter (absent without coarse-graining).
std::vector<std::pair<std::string, double>> case_knob_values(const Simulation& sim, const scene::Scene& sc);

/// Prints, for each knob, the error band of every measured observable at the case's setting (or
/// that the setting lies outside the measured range), its CPU cost relative to the most accurate
/// measured setting, and with `target_error` (relative, e.g. 0.05) the cheapest measured setting
/// within it and the key to set. With `case_path`, the problems of the table measured on that very
/// case (`AccuracyTable::measured_on`) are named as such; the others are reference problems.
void print_accuracy_advice(const measure::AccuracyTable& table, const std::vector<std::pair<std::string, double>>& knobs,
                           std::optional<double> target_error, std::ostream& out, const std::string& case_path = {});

}  // namespace screwdem::sim
