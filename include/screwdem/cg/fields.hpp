#pragma once
/// \file
/// Time-averaged coarse-grained fields as plain arrays with their metadata, ready for any writer
/// (the io module writes them to HDF5; layout in docs/coarse-graining.md, "Output layout").

#include <array>
#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

#include "screwdem/cg/grid.hpp"
#include "screwdem/cg/kernel.hpp"

namespace screwdem::cg {

/// One field on the grid: `components` values per cell, cell-major (values[cell * components + c]),
/// cells in C order (axis 0 slowest). Tensors are row-major 3×3 in the local frame of the grid.
struct Field {
    std::string name;            ///< e.g. "density"
    std::string unit;            ///< SI unit, e.g. "kg/m^3"
    std::size_t components;      ///< 1 (scalar), 3 (vector) or 9 (tensor)
    std::vector<double> values;  ///< size() = cells × components
};

/// The averaged fields of a CoarseGrainer and what is needed to interpret them.
struct Fields {
    CoordinateSystem system = CoordinateSystem::cartesian;  ///< grid coordinates
    std::array<std::string, 3> axis_names;                  ///< e.g. {"r", "zeta", "phi"}
    std::array<std::string, 3> axis_units;                  ///< "m" or "rad"
    std::array<std::size_t, 3> shape{};                     ///< cells per axis
    std::array<bool, 3> averaged{};                         ///< axes averaged out (one cell)
    std::array<std::vector<double>, 3> centres;             ///< cell centres per axis
    std::array<std::vector<double>, 3> edges;               ///< cell edges per axis (cells + 1)
    std::vector<double> cell_volume;                        ///< [m³] per cell
    std::vector<double> nodes;                              ///< Cartesian node positions [m], (n0+1)(n1+1)(n2+1)×3
    std::vector<Field> fields;                              ///< the fields, see CoarseGrainer::fields()
    KernelType kernel = KernelType::gaussian;               ///< kernel shape
    double width = 0.0;                                     ///< kernel width w [m]
    double cutoff = 0.0;                                    ///< kernel support half-width [m]
    std::uint64_t samples = 0;                              ///< number of samples averaged
    double pitch = 0.0;                                     ///< helix pitch [m] (helical grids)

    /// Number of cells.
    std::size_t size() const { return shape[0] * shape[1] * shape[2]; }
    /// Flat index of cell (i0, i1, i2).
    std::size_t index(std::size_t i0, std::size_t i1, std::size_t i2) const {
        return (i0 * shape[1] + i1) * shape[2] + i2;
    }
    /// The field called `name`; throws std::out_of_range if absent.
    const Field& get(std::string_view name) const;
    /// Component c of field `name` in cell `cell`.
    double at(std::string_view name, std::size_t cell, std::size_t c = 0) const {
        const Field& f = get(name);
        return f.values[cell * f.components + c];
    }
};

}  // namespace screwdem::cg
