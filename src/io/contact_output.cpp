#include <string>
#include <vector>

#include "snapshot_extras.hpp"

namespace screwdem::io::detail {

namespace {

const double* as_doubles(const std::vector<Vec3>& v) { return reinterpret_cast<const double*>(v.data()); }

void units(const h5::Handle& d, const char* u) { h5::write_attribute(d.get(), "units", std::string(u)); }

std::string joined(const std::vector<std::string>& names) {
    std::string s;
    for (std::size_t k = 0; k < names.size(); ++k) s += (k ? "," : "") + names[k];
    return s;
}

}  // namespace

double snapshot_extras_bytes(std::size_t n, const SnapshotExtras& e) {
    double bytes = 24.0 * static_cast<double>(n) * ((e.force ? 1 : 0) + (e.torque ? 1 : 0));
    if (e.contacts) bytes += 128.0 * static_cast<double>(e.contacts->size()) + 4096.0;
    return bytes;
}

std::size_t write_snapshot_extras(hid_t g, const particles::ParticleStore& p, const SnapshotExtras& e) {
    std::size_t objects = 0;
    const hsize_t n = p.size();
    if (e.force) {
        units(h5::write_dataset(g, "force", {n, 3}, as_doubles(p.force)), "N");
        ++objects;
    }
    if (e.torque) {
        // A law without torque leaves the array empty or zero: zeros are written then.
        const std::vector<Vec3> zero(p.torque.size() == p.size() ? 0 : p.size());
        units(h5::write_dataset(g, "torque", {n, 3}, as_doubles(zero.empty() ? p.torque : zero)), "N m");
        ++objects;
    }
    if (e.contacts) {
        const ContactList& c = *e.contacts;
        const hsize_t m = c.size();
        h5::Handle group = h5::open_or_create_group(g, "contacts");
        h5::write_attribute(group.get(), "count", static_cast<std::int64_t>(m));
        h5::write_attribute(group.get(), "wall_names", joined(c.wall_names));
        units(h5::write_dataset(group.get(), "id_i", {m}, c.id_i.data()), "1");
        units(h5::write_dataset(group.get(), "id_j", {m}, c.id_j.data()), "1");
        units(h5::write_dataset(group.get(), "wall", {m}, c.wall.data()), "1");
        units(h5::write_dataset(group.get(), "point", {m, 3}, as_doubles(c.point)), "m");
        units(h5::write_dataset(group.get(), "force", {m, 3}, as_doubles(c.force)), "N");
        units(h5::write_dataset(group.get(), "branch", {m, 3}, as_doubles(c.branch)), "m");
        units(h5::write_dataset(group.get(), "branch_j", {m, 3}, as_doubles(c.branch_j)), "m");
        units(h5::write_dataset(group.get(), "overlap", {m}, c.overlap.data()), "m");
        objects += 9;
    }
    return objects;
}

ExistingExtras existing_extras(hid_t file, const std::string& group) {
    ExistingExtras x;
    x.force = h5::exists(file, group + "/force");
    x.torque = h5::exists(file, group + "/torque");
    x.contacts = h5::exists(file, group + "/contacts/overlap");
    if (x.contacts) {
        std::vector<hsize_t> dims;
        h5::read_all<double>(file, group + "/contacts/overlap", &dims);
        x.contact_count = dims.empty() ? 0 : static_cast<std::size_t>(dims[0]);
    }
    return x;
}

void add_particle_arrays(XdmfGrid& grid, const std::string& group, bool force, bool torque) {
    if (force) grid.arrays.push_back({"force", group + "/force", 3, "Float", 8, false});
    if (torque) grid.arrays.push_back({"torque", group + "/torque", 3, "Float", 8, false});
}

XdmfGrid contact_grid(const std::string& group, std::size_t n) {
    const std::string c = group + "/contacts";
    XdmfGrid grid;
    grid.name = "contacts";
    grid.points = n;
    grid.geometry_path = c + "/point";
    grid.arrays = {{"force", c + "/force", 3, "Float", 8, false},
                   {"branch", c + "/branch", 3, "Float", 8, false},
                   {"branch_j", c + "/branch_j", 3, "Float", 8, false},
                   {"overlap", c + "/overlap", 1, "Float", 8, false},
                   {"id_i", c + "/id_i", 1, "UInt", 8, false},
                   {"id_j", c + "/id_j", 1, "Int", 8, false},
                   {"wall", c + "/wall", 1, "Int", 8, false}};
    return grid;
}

}  // namespace screwdem::io::detail
