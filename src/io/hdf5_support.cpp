#include "screwdem/io/hdf5_support.hpp"

namespace screwdem::io::h5 {

namespace {
/// Deletes an existing attribute so it can be rewritten with a possibly different shape.
void remove_if_present(hid_t obj, const std::string& name) {
    if (H5Aexists(obj, name.c_str()) > 0) check(H5Adelete(obj, name.c_str()), "delete attribute " + name);
}

void write_simple(hid_t obj, const std::string& name, hid_t type, hid_t space, const void* data) {
    remove_if_present(obj, name);
    Handle attr(H5Acreate2(obj, name.c_str(), type, space, H5P_DEFAULT, H5P_DEFAULT), "create attribute " + name);
    check(H5Awrite(attr.get(), type, data), "write attribute " + name);
}

/// Overwrites an existing scalar attribute of the same type class in place (no delete/create, so
/// the object header keeps its layout: commit counters are rewritten by a single header write).
bool overwrite_scalar(hid_t obj, const std::string& name, hid_t type, const void* value) {
    if (H5Aexists(obj, name.c_str()) <= 0) return false;
    Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name);
    Handle space(H5Aget_space(attr.get()), "attribute space");
    Handle ftype(H5Aget_type(attr.get()), "attribute type");
    if (H5Sget_simple_extent_type(space.get()) != H5S_SCALAR || H5Tget_class(ftype.get()) != H5Tget_class(type))
        return false;
    check(H5Awrite(attr.get(), type, value), "write attribute " + name);
    return true;
}
}  // namespace

void write_attribute(hid_t obj, const std::string& name, double value) {
    if (overwrite_scalar(obj, name, H5T_NATIVE_DOUBLE, &value)) return;
    Handle space(H5Screate(H5S_SCALAR), "scalar space");
    write_simple(obj, name, H5T_NATIVE_DOUBLE, space.get(), &value);
}

void write_attribute(hid_t obj, const std::string& name, std::int64_t value) {
    if (overwrite_scalar(obj, name, H5T_NATIVE_INT64, &value)) return;
    Handle space(H5Screate(H5S_SCALAR), "scalar space");
    write_simple(obj, name, H5T_NATIVE_INT64, space.get(), &value);
}

void write_attribute(hid_t obj, const std::string& name, const std::vector<double>& value) {
    const hsize_t n = value.size();
    Handle space(n == 0 ? H5Screate(H5S_NULL) : H5Screate_simple(1, &n, nullptr), "array space");
    remove_if_present(obj, name);
    Handle attr(H5Acreate2(obj, name.c_str(), H5T_NATIVE_DOUBLE, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                "create attribute " + name);
    if (n > 0) check(H5Awrite(attr.get(), H5T_NATIVE_DOUBLE, value.data()), "write attribute " + name);
}

void write_attribute(hid_t obj, const std::string& name, const std::string& value) {
    // Fixed-length, null-terminated ASCII: read by h5py as bytes/str and by every HDF5 tool.
    Handle type(H5Tcopy(H5T_C_S1), "string type");
    check(H5Tset_size(type.get(), value.size() + 1), "string size");
    check(H5Tset_strpad(type.get(), H5T_STR_NULLTERM), "string pad");
    Handle space(H5Screate(H5S_SCALAR), "scalar space");
    write_simple(obj, name, type.get(), space.get(), value.c_str());
}

}  // namespace screwdem::io::h5
