#pragma once
/// \file
/// Internal to the io module (its sources and tests): RAII ownership of HDF5 identifiers and the
/// few typed helpers RunFile needs. This is the only header that includes hdf5.h; no other
/// module may include it (the rest of screwdem sees HDF5 only through io::RunFile).

#include <hdf5.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

#include "screwdem/core/error.hpp"

namespace screwdem::io::h5 {

/// Stops the library from printing its error stack on stderr (hundreds of lines for one failed
/// write); screwdem reports the failure itself, in one line built by fail(). Idempotent.
inline void quiet_errors() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }

namespace detail {
/// The system error a failed HDF5 call left on its error stack: the file driver records
/// "filename = '...', ..., errno = N, error message = '...'" (H5FDsec2.c).
struct SystemError {
    std::string file, message;
};
inline herr_t find_system_error(unsigned, const H5E_error2_t* e, void* data) {
    auto* out = static_cast<SystemError*>(data);
    if (!e->desc || !out->message.empty()) return 0;
    const std::string d = e->desc;
    const auto text_after = [&](const std::string& tag) -> std::string {
        const auto b = d.find(tag);
        if (b == std::string::npos) return {};
        const auto e2 = d.find('\'', b + tag.size());
        return e2 == std::string::npos ? std::string() : d.substr(b + tag.size(), e2 - b - tag.size());
    };
    out->message = text_after("error message = '");
    if (!out->message.empty()) out->file = text_after("filename = '");
    return 0;
}
}  // namespace detail

/// Throws for a failed call: screwdem::OutputError "cannot write '<file>': no space left on
/// device (HDF5: <what>)" when the library recorded a system error, else std::runtime_error
/// ("HDF5: <what>"). Reads the error stack, so call it right after the failing call.
[[noreturn]] inline void fail(const std::string& what) {
    detail::SystemError se;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_DOWNWARD, detail::find_system_error, &se);
    if (se.message.empty()) throw std::runtime_error("HDF5: " + what);
    std::string m = se.message;
    if (m.size() > 1 && m[0] >= 'A' && m[0] <= 'Z' && !(m[1] >= 'A' && m[1] <= 'Z'))
        m[0] = static_cast<char>(m[0] - 'A' + 'a');
    throw OutputError("cannot write '" + se.file + "': " + m + " (HDF5: " + what + ")");
}

/// Owns one HDF5 identifier and closes it with the matching H5?close on destruction.
class Handle {
public:
    /// Takes ownership of id (negative ids, i.e. failures, throw through fail(what)).
    Handle(hid_t id, const std::string& what) : id_(id) {
        if (id_ < 0) fail(what);
    }
    Handle() = default;
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    Handle(Handle&& o) noexcept : id_(std::exchange(o.id_, H5I_INVALID_HID)) {}
    Handle& operator=(Handle&& o) noexcept {
        if (this != &o) {
            reset();
            id_ = std::exchange(o.id_, H5I_INVALID_HID);
        }
        return *this;
    }
    ~Handle() { reset(); }
    /// The raw identifier for C API calls.
    hid_t get() const { return id_; }
    /// Gives up the identifier without closing it (RunFile::abandon()).
    hid_t release() { return std::exchange(id_, H5I_INVALID_HID); }
    /// True when an identifier is held.
    bool valid() const { return id_ >= 0; }
    /// Closes the identifier now (safe to call twice).
    void reset() {
        if (id_ < 0) return;
        switch (H5Iget_type(id_)) {
            case H5I_FILE: H5Fclose(id_); break;
            case H5I_GROUP: H5Gclose(id_); break;
            case H5I_DATASET: H5Dclose(id_); break;
            case H5I_DATASPACE: H5Sclose(id_); break;
            case H5I_DATATYPE: H5Tclose(id_); break;
            case H5I_ATTR: H5Aclose(id_); break;
            case H5I_GENPROP_LST: H5Pclose(id_); break;
            default: break;
        }
        id_ = H5I_INVALID_HID;
    }

private:
    hid_t id_ = H5I_INVALID_HID;
};

/// Throws (see fail()) when status < 0.
inline void check(herr_t status, const std::string& what) {
    if (status < 0) fail(what);
}

/// HDF5 memory/file type of a C++ element type.
template <class T>
hid_t native_type();
template <>
inline hid_t native_type<double>() {
    return H5T_NATIVE_DOUBLE;
}
template <>
inline hid_t native_type<std::int64_t>() {
    return H5T_NATIVE_INT64;
}
template <>
inline hid_t native_type<std::uint64_t>() {
    return H5T_NATIVE_UINT64;
}
template <>
inline hid_t native_type<std::uint32_t>() {
    return H5T_NATIVE_UINT32;
}

/// True when the link `path` exists (every intermediate group must exist or the answer is false).
inline bool exists(hid_t loc, const std::string& path) {
    std::size_t pos = 0;
    while (true) {
        pos = path.find('/', pos + 1);
        const std::string part = path.substr(0, pos);
        if (!part.empty() && part != "/" && H5Lexists(loc, part.c_str(), H5P_DEFAULT) <= 0) return false;
        if (pos == std::string::npos) return true;
    }
}

/// Opens group `path`, creating it and missing parents.
inline Handle open_or_create_group(hid_t loc, const std::string& path) {
    if (exists(loc, path)) return Handle(H5Gopen2(loc, path.c_str(), H5P_DEFAULT), "open group " + path);
    Handle lcpl(H5Pcreate(H5P_LINK_CREATE), "lcpl");
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), "lcpl intermediate");
    return Handle(H5Gcreate2(loc, path.c_str(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT), "create group " + path);
}

/// Writes (or replaces) a scalar double attribute.
void write_attribute(hid_t obj, const std::string& name, double value);
/// Writes (or replaces) a scalar int64 attribute.
void write_attribute(hid_t obj, const std::string& name, std::int64_t value);
/// Writes (or replaces) a 1-D double array attribute.
void write_attribute(hid_t obj, const std::string& name, const std::vector<double>& value);
/// Writes (or replaces) a fixed-length string attribute (ASCII, null-terminated).
void write_attribute(hid_t obj, const std::string& name, const std::string& value);

/// Reads a scalar attribute as int64 (converted by the library); `fallback` when it is absent.
inline std::int64_t read_int_attribute(hid_t obj, const std::string& name, std::int64_t fallback) {
    if (H5Aexists(obj, name.c_str()) <= 0) return fallback;
    Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name);
    std::int64_t v = fallback;
    check(H5Aread(attr.get(), H5T_NATIVE_INT64, &v), "read attribute " + name);
    return v;
}

/// Reads a scalar attribute as double; `fallback` when it is absent.
inline double read_double_attribute(hid_t obj, const std::string& name, double fallback) {
    if (H5Aexists(obj, name.c_str()) <= 0) return fallback;
    Handle attr(H5Aopen(obj, name.c_str(), H5P_DEFAULT), "open attribute " + name);
    double v = fallback;
    check(H5Aread(attr.get(), H5T_NATIVE_DOUBLE, &v), "read attribute " + name);
    return v;
}

/// Reads a whole dataset converted to T (row-major); also returns its dimensions.
template <class T>
std::vector<T> read_all(hid_t loc, const std::string& name, std::vector<hsize_t>* dims = nullptr) {
    Handle set(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name);
    Handle space(H5Dget_space(set.get()), "space " + name);
    std::vector<hsize_t> d(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
    H5Sget_simple_extent_dims(space.get(), d.data(), nullptr);
    std::vector<T> v(static_cast<std::size_t>(H5Sget_simple_extent_npoints(space.get())));
    if (!v.empty())
        check(H5Dread(set.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()), "read " + name);
    if (dims) *dims = d;
    return v;
}

/// Creates a contiguous dataset of the given dims and writes `data` (row-major) into it.
template <class T>
Handle write_dataset(hid_t loc, const std::string& name, const std::vector<hsize_t>& dims, const T* data) {
    Handle space(H5Screate_simple(static_cast<int>(dims.size()), dims.data(), nullptr), "space " + name);
    Handle lcpl(H5Pcreate(H5P_LINK_CREATE), "lcpl");
    check(H5Pset_create_intermediate_group(lcpl.get(), 1), "lcpl intermediate");
    Handle set(H5Dcreate2(loc, name.c_str(), native_type<T>(), space.get(), lcpl.get(), H5P_DEFAULT, H5P_DEFAULT),
               "create dataset " + name);
    hsize_t n = 1;
    for (hsize_t d : dims) n *= d;
    if (n > 0) check(H5Dwrite(set.get(), native_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, data), "write " + name);
    return set;
}

/// An extendible, chunked dataset of rows (1-D when columns == 0, else rows × columns) that grows
/// by appending; used for time series and tables.
class AppendableDataset {
public:
    AppendableDataset() = default;
    /// Creates `name` under loc with element type T, unlimited rows and `chunk_rows` rows per chunk.
    template <class T>
    static AppendableDataset create(hid_t loc, const std::string& name, hsize_t columns, hsize_t chunk_rows) {
        AppendableDataset a;
        a.type_ = native_type<T>();
        a.columns_ = columns;
        const int rank = columns == 0 ? 1 : 2;
        const hsize_t dims[2] = {0, columns};
        const hsize_t maxdims[2] = {H5S_UNLIMITED, columns};
        const hsize_t chunk[2] = {chunk_rows, columns == 0 ? 1 : columns};
        Handle space(H5Screate_simple(rank, dims, maxdims), "space " + name);
        Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), "dcpl");
        check(H5Pset_chunk(dcpl.get(), rank, chunk), "chunk " + name);
        // Chunks are allocated when first written (the default for chunked data); without
        // compression a chunk never moves, so appending rewrites only the tail chunk in place.
        Handle lcpl(H5Pcreate(H5P_LINK_CREATE), "lcpl");
        check(H5Pset_create_intermediate_group(lcpl.get(), 1), "lcpl intermediate");
        a.set_ = Handle(H5Dcreate2(loc, name.c_str(), a.type_, space.get(), lcpl.get(), dcpl.get(), H5P_DEFAULT),
                        "create dataset " + name);
        return a;
    }
    /// Opens an existing appendable dataset (its current row count is read from the file).
    static AppendableDataset open(hid_t loc, const std::string& name) {
        AppendableDataset a;
        a.set_ = Handle(H5Dopen2(loc, name.c_str(), H5P_DEFAULT), "open dataset " + name);
        Handle type(H5Dget_type(a.set_.get()), "type " + name);
        Handle space(H5Dget_space(a.set_.get()), "space " + name);
        hsize_t dims[2] = {0, 0};
        const int rank = H5Sget_simple_extent_dims(space.get(), dims, nullptr);
        a.rows_ = dims[0];
        a.columns_ = rank == 2 ? dims[1] : 0;
        // Remember the matching native type for writes.
        if (H5Tget_class(type.get()) == H5T_FLOAT) a.type_ = H5T_NATIVE_DOUBLE;
        else if (H5Tget_sign(type.get()) == H5T_SGN_NONE) a.type_ = H5T_NATIVE_UINT64;
        else a.type_ = H5T_NATIVE_INT64;
        return a;
    }
    /// Appends `nrows` rows (nrows × max(columns,1) elements of the dataset's type, row-major).
    void append(const void* data, hsize_t nrows) {
        if (nrows == 0) return;
        const int rank = columns_ == 0 ? 1 : 2;
        const hsize_t newdims[2] = {rows_ + nrows, columns_};
        check(H5Dset_extent(set_.get(), newdims), "extend dataset");
        Handle file_space(H5Dget_space(set_.get()), "space");
        const hsize_t start[2] = {rows_, 0};
        const hsize_t count[2] = {nrows, columns_};
        check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr), "select");
        Handle mem_space(H5Screate_simple(rank, count, nullptr), "memspace");
        check(H5Dwrite(set_.get(), type_, mem_space.get(), file_space.get(), H5P_DEFAULT, data), "append rows");
        rows_ += nrows;
    }
    /// Shrinks (or keeps) the dataset to `rows` rows.
    void truncate(hsize_t rows) {
        if (rows >= rows_) return;
        const hsize_t newdims[2] = {rows, columns_};
        check(H5Dset_extent(set_.get(), newdims), "truncate dataset");
        rows_ = rows;
    }
    /// Gives up the dataset identifier without closing it.
    void release() { set_.release(); }
    /// Rows written so far.
    hsize_t rows() const { return rows_; }
    /// Columns (0 for a 1-D dataset).
    hsize_t columns() const { return columns_; }
    /// The dataset identifier.
    hid_t id() const { return set_.get(); }

private:
    Handle set_;
    hid_t type_ = H5T_NATIVE_DOUBLE;
    hsize_t rows_ = 0, columns_ = 0;
};

}  // namespace screwdem::io::h5
