#include "screwdem/io/xdmf.hpp"

#include <algorithm>
#include <cstdio>
#include <stdexcept>

namespace screwdem::io {

std::string xml_escape(const std::string& s) {
    std::string out;
    out.reserve(s.size());
    for (const char c : s) {
        switch (c) {
            case '&': out += "&amp;"; break;
            case '<': out += "&lt;"; break;
            case '>': out += "&gt;"; break;
            case '"': out += "&quot;"; break;
            case '\'': out += "&apos;"; break;
            default: out += c;
        }
    }
    return out;
}

void XdmfSeries::add_particles(double time, XdmfGrid grid, std::vector<XdmfGrid> companions) {
    if (!particles_.empty() && time < particles_.back().time)
        throw std::invalid_argument("XdmfSeries: particle snapshot times must not decrease");
    invalidate_from(time);
    particles_.push_back({time, std::move(grid), std::move(companions)});
}

void XdmfSeries::add_mesh(double time, XdmfGrid grid) {
    auto it = std::find_if(meshes_.begin(), meshes_.end(),
                           [&](const std::vector<Frame>& m) { return m.front().grid.name == grid.name; });
    if (it == meshes_.end()) {
        meshes_.push_back({});
        it = meshes_.end() - 1;
    } else if (time < it->back().time) {
        throw std::invalid_argument("XdmfSeries: frame times of mesh '" + grid.name + "' must not decrease");
    }
    invalidate_from(time);
    it->push_back({time, std::move(grid), {}});
}

void XdmfSeries::invalidate_from(double time) {
    while (!levels_.empty() && levels_.back().first >= time) levels_.pop_back();
}

namespace {

std::string num(double d) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.17g", d);
    return buf;
}

void data_item(std::string& out, const std::string& indent, std::size_t rows, std::size_t cols, const std::string& type,
               int precision, const std::string& h5_file, const std::string& path) {
    out += indent + "<DataItem Format=\"HDF\" NumberType=\"" + type + "\" Precision=\"" + std::to_string(precision) +
           "\" Dimensions=\"" + std::to_string(rows) +
           (cols > 1 ? std::string(" ").append(std::to_string(cols)) : std::string()) + "\">" + xml_escape(h5_file) +
           ":" + xml_escape(path) + "</DataItem>\n";
}

void grid_xml(std::string& out, const XdmfGrid& g, const std::string& h5_file) {
    const std::string i3 = "        ", i4 = i3 + "  ", i5 = i4 + "  ";
    out += i3 + "<Grid Name=\"" + xml_escape(g.name) + "\" GridType=\"Uniform\">\n";
    if (g.triangles) {
        out += i4 + "<Topology TopologyType=\"Triangle\" NumberOfElements=\"" + std::to_string(g.cells) +
               "\" NodesPerElement=\"3\">\n";
        data_item(out, i5, g.cells, 3, "UInt", 4, h5_file, g.topology_path);
        out += i4 + "</Topology>\n";
    } else {
        // Polyvertex without a connectivity array: one vertex cell per point, in point order.
        out += i4 + "<Topology TopologyType=\"Polyvertex\" NumberOfElements=\"" + std::to_string(g.points) +
               "\" NodesPerElement=\"1\"/>\n";
    }
    out += i4 + "<Geometry GeometryType=\"XYZ\">\n";
    data_item(out, i5, g.points, 3, "Float", 8, h5_file, g.geometry_path);
    out += i4 + "</Geometry>\n";
    for (const XdmfArray& a : g.arrays) {
        const std::size_t rows = a.on_cells ? g.cells : g.points;
        out += i4 + "<Attribute Name=\"" + xml_escape(a.name) + "\" AttributeType=\"" +
               (a.components == 3 ? "Vector" : "Scalar") + "\" Center=\"" + (a.on_cells ? "Cell" : "Node") + "\">\n";
        data_item(out, i5 + "", rows, a.components, a.number_type, a.precision, h5_file, a.h5_path);
        out += i4 + "</Attribute>\n";
    }
    out += i3 + "</Grid>\n";
}

/// Index of the last frame with time <= t, or -1 (frames are sorted by time).
template <class F>
long latest_at(const std::vector<F>& frames, double t) {
    const auto it = std::upper_bound(frames.begin(), frames.end(), t, [](double v, const F& f) { return v < f.time; });
    return static_cast<long>(it - frames.begin()) - 1;
}

}  // namespace

std::string XdmfSeries::render(const std::string& h5_file) const {
    if (h5_file != cached_file_) {
        levels_.clear();
        cached_file_ = h5_file;
    }
    std::vector<double> times;
    for (const Frame& f : particles_) times.push_back(f.time);
    for (const auto& m : meshes_)
        for (const Frame& f : m) times.push_back(f.time);
    std::sort(times.begin(), times.end());
    times.erase(std::unique(times.begin(), times.end()), times.end());

    for (std::size_t i = levels_.size(); i < times.size(); ++i) {
        const double t = times[i];
        std::string out;
        out += "      <Grid Name=\"t=" + num(t) + "\" GridType=\"Collection\" CollectionType=\"Spatial\">\n";
        out += "        <Time Value=\"" + num(t) + "\"/>\n";
        const long p = latest_at(particles_, t);
        // An empty snapshot has no points; a zero-sized grid only confuses the readers.
        if (p >= 0 && particles_[static_cast<std::size_t>(p)].grid.points > 0)
            grid_xml(out, particles_[static_cast<std::size_t>(p)].grid, h5_file);
        if (p >= 0)
            for (const XdmfGrid& c : particles_[static_cast<std::size_t>(p)].companions)
                if (c.points > 0) grid_xml(out, c, h5_file);
        for (const auto& m : meshes_) {
            const long k = latest_at(m, t);
            if (k >= 0) grid_xml(out, m[static_cast<std::size_t>(k)].grid, h5_file);
        }
        out += "      </Grid>\n";
        levels_.emplace_back(t, std::move(out));
    }

    std::size_t size = 256;
    for (const auto& l : levels_) size += l.second.size();
    std::string out;
    out.reserve(size);
    out += "<?xml version=\"1.0\" ?>\n";
    out += "<Xdmf Version=\"3.0\">\n";
    out += "  <Domain>\n";
    out += "    <Grid Name=\"run\" GridType=\"Collection\" CollectionType=\"Temporal\">\n";
    for (const auto& l : levels_) out += l.second;
    out += "    </Grid>\n";
    out += "  </Domain>\n";
    out += "</Xdmf>\n";
    return out;
}

}  // namespace screwdem::io
