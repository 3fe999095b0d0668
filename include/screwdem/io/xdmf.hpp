#pragma once
/// \file
/// The XDMF (eXtensible Data Model and Format, version 3) description of run.h5, so ParaView and
/// VisIt open the particle snapshots and wall meshes directly. Pure text: the heavy data stays in
/// run.h5 and the XML only points to it ("run.h5:/snapshots/000003/position").
///
/// Time semantics: the XML holds one temporal collection; its time levels are the union of the
/// particle snapshot times and the mesh frame times. At each level a spatial collection shows the
/// latest particle snapshot and the latest frame of every mesh at or before that time ("sample and
/// hold"), so a static wall added once at t = 0 appears in every frame.

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace screwdem::io {

/// One array attached to the points (or cells) of a grid.
struct XdmfArray {
    std::string name;                   ///< shown in ParaView, e.g. "velocity"
    std::string h5_path;                ///< dataset path inside the HDF5 file
    std::size_t components = 1;         ///< 1 = Scalar, 3 = Vector
    std::string number_type = "Float";  ///< XDMF NumberType: Float | Int | UInt
    int precision = 8;                  ///< bytes per component
    bool on_cells = false;              ///< Center="Cell" instead of "Node"
};

/// One grid: particles as Polyvertex (points only) or a wall as a Triangle mesh.
struct XdmfGrid {
    std::string name;               ///< "particles" or the mesh name
    bool triangles = false;         ///< Triangle topology (else Polyvertex)
    std::size_t points = 0;         ///< number of points (particles or vertices)
    std::size_t cells = 0;          ///< number of triangles (Triangle topology only)
    std::string geometry_path;      ///< N×3 float64 coordinates [m]
    std::string topology_path;      ///< T×3 uint32 vertex indices (Triangle topology only)
    std::vector<XdmfArray> arrays;  ///< point/cell data
};

/// The evolving set of frames; render() produces the whole XML document.
class XdmfSeries {
public:
    /// Adds a particle snapshot at time t [s]; times must not decrease. `companions` are shown
    /// with it at the same time levels (e.g. its contact list); empty ones are left out.
    void add_particles(double time, XdmfGrid grid, std::vector<XdmfGrid> companions = {});
    /// Adds a frame of mesh `grid.name` at time t [s]; times of one mesh must not decrease.
    void add_mesh(double time, XdmfGrid grid);
    /// The XDMF document; `h5_file` is the data file name as seen from the XML (e.g. "run.h5").
    std::string render(const std::string& h5_file) const;

private:
    struct Frame {
        double time;
        XdmfGrid grid;
        std::vector<XdmfGrid> companions;
    };
    void invalidate_from(double time);
    std::vector<Frame> particles_;
    std::vector<std::vector<Frame>> meshes_;  // one list per mesh name, in order of first appearance
    // Rendered time levels: a new frame at time t changes only levels at times >= t, so the XML of
    // earlier levels is kept and a rewrite after each snapshot costs O(new levels) to build.
    mutable std::vector<std::pair<double, std::string>> levels_;
    mutable std::string cached_file_;
};

/// Escapes & < > " ' for XML attribute values and text.
std::string xml_escape(const std::string& s);

}  // namespace screwdem::io
