#pragma once
// Grid and unknown layout of the screw-channel velocity problem (nonlocal_screw.hpp), shared by the
// velocity solver (screw_velocity.cpp) and the channel solver (nonlocal_screw.cpp). Private to
// src/theory.
#include "screwdem/theory/nonlocal_screw.hpp"

#include <cmath>
#include <vector>

namespace screwdem::theory::screw {

/// Unknowns per node: U, w_r, w_eta, tau_r/mu, tau_eta/mu.
enum Var { vU = 0, vWr = 1, vWe = 2, vTr = 3, vTe = 4 };
/// Number of unknowns per node.
constexpr int n_vars = 5;

/// Grid, geometry and the unknown layout of the velocity problem.
struct Layout {
    int Nr = 0, Nz = 0;                                   ///< intervals along r and zeta
    double Rs = 0, Rb = 0, c = 0, W = 0, hr = 0, hz = 0;  ///< radii, p/2pi, channel width, steps [m]
    std::vector<int> col;                                 ///< node * n_vars + var -> unknown index, -1 if absent
    int n = 0;                                            ///< number of unknowns
    /// Row-major node index.
    int node(int i, int j) const { return i * (Nz + 1) + j; }
    /// Radius of row i [m].
    double r(int i) const { return Rs + hr * i; }
    /// Axial distance of column j from the pushing face [m].
    double zeta(int j) const { return hz * j; }
    /// |xi| = sqrt(r^2 + c^2) at row i [m].
    double s(int i) const { return std::sqrt(r(i) * r(i) + c * c); }
    /// True at the four corners (no unknowns there).
    bool corner(int i, int j) const { return (i == 0 || i == Nr) && (j == 0 || j == Nz); }
    /// Unknown index of variable v at (i, j), -1 if absent.
    int at(int i, int j, int v) const { return col[node(i, j) * n_vars + v]; }
};

/// Validates the parameters and lays out the unknowns (std::invalid_argument on bad input).
Layout make_layout(const ScrewChannelParams& params);
/// Trapezoidal weights of int f r dr dzeta on the grid.
std::vector<double> area_weights(const Layout& layout);

}  // namespace screwdem::theory::screw
