#include "screwdem/io/checkpoint.hpp"

#include <cstdint>
#include <cstring>
#include <string_view>
#include <sstream>
#include <stdexcept>
#include <type_traits>

#include "screwdem/core/error.hpp"
#include "screwdem/io/atomic_file.hpp"

namespace screwdem::io {

namespace {

constexpr char magic[8] = {'S', 'D', 'E', 'M', 'C', 'K', 'P', 'T'};
constexpr std::uint32_t endian_probe = 0x01020304u;
constexpr std::size_t header_size = 8 + 4 + 4 + 8;

/// Collects the payload as a sequence of pieces: arrays as views into the checkpoint's own vectors
/// (not copied: the payload of 10^6 particles is hundreds of MB), scalars and strings in a small
/// owned buffer. Values are raw native bytes (the byte order is recorded by the probe).
class Writer {
public:
    template <class T>
    void put(const T& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        own(reinterpret_cast<const char*>(&v), sizeof(T));
    }
    template <class T>
    void put_array(const std::vector<T>& v) {
        static_assert(std::is_trivially_copyable_v<T>);
        if (!v.empty()) pieces_.push_back({reinterpret_cast<const char*>(v.data()), v.size() * sizeof(T), false});
        size_ += v.size() * sizeof(T);
    }
    void put_string(const std::string& s) {
        put<std::uint64_t>(s.size());
        own(s.data(), s.size());
    }
    void put_raw(const char* p, std::size_t n) { own(p, n); }
    /// Total bytes so far.
    std::size_t size() const { return size_; }
    /// The pieces in order (valid while this Writer and the written vectors live, unchanged).
    std::vector<std::string_view> views() const {
        std::vector<std::string_view> v;
        v.reserve(pieces_.size());
        for (const Piece& p : pieces_)
            v.emplace_back(p.owned ? owned_.data() + reinterpret_cast<std::uintptr_t>(p.data) : p.data, p.size);
        return v;
    }

private:
    struct Piece {
        const char* data;  ///< pointer, or offset into owned_ when owned
        std::size_t size;
        bool owned;
    };
    void own(const char* p, std::size_t n) {
        // Consecutive owned bytes extend the last owned piece.
        if (!pieces_.empty() && pieces_.back().owned &&
            reinterpret_cast<std::uintptr_t>(pieces_.back().data) + pieces_.back().size == owned_.size())
            pieces_.back().size += n;
        else pieces_.push_back({reinterpret_cast<const char*>(static_cast<std::uintptr_t>(owned_.size())), n, true});
        owned_.append(p, n);
        size_ += n;
    }
    std::vector<Piece> pieces_;
    std::string owned_;
    std::size_t size_ = 0;
};

/// Bounds-checked reader; every failure names the section being read.
class Reader {
public:
    Reader(const std::string& path, const char* data, std::size_t size) : path_(path), p_(data), end_(data + size) {}
    void section(const char* name) { section_ = name; }
    template <class T>
    T get() {
        T v;
        need(sizeof(T));
        std::memcpy(&v, p_, sizeof(T));
        p_ += sizeof(T);
        return v;
    }
    template <class T>
    void get_array(std::vector<T>& v, std::uint64_t n) {
        if (n > static_cast<std::uint64_t>(end_ - p_) / sizeof(T)) fail("array longer than the remaining data");
        v.resize(n);
        if (n) std::memcpy(v.data(), p_, n * sizeof(T));
        p_ += n * sizeof(T);
    }
    std::string get_string() {
        const auto n = get<std::uint64_t>();
        if (n > static_cast<std::uint64_t>(end_ - p_)) fail("string longer than the remaining data");
        std::string s(p_, n);
        p_ += n;
        return s;
    }
    bool at_end() const { return p_ == end_; }
    [[noreturn]] void fail(const std::string& what) const {
        throw InputError({path_, 0, 0}, "", std::string("corrupt checkpoint: ") + what + " in section '" + section_ + "'",
                         "use another checkpoint or restart from scratch");
    }

private:
    void need(std::size_t n) {
        if (static_cast<std::size_t>(end_ - p_) < n) fail("unexpected end of data");
    }
    std::string path_;
    const char* p_;
    const char* end_;
    const char* section_ = "";
};

template <class T>
void check_size(const std::vector<T>& v, std::size_t n, const char* name) {
    if (v.size() != n)
        throw std::invalid_argument(std::string("write_checkpoint: ") + name + " has " + std::to_string(v.size()) +
                                    " entries, expected " + std::to_string(n));
}

void encode_payload(const Checkpoint& c, Writer& w) {
    const auto& p = c.particles;
    const std::size_t n = p.size();
    check_size(p.velocity, n, "velocity");
    check_size(p.angular_velocity, n, "angular_velocity");
    check_size(p.force, n, "force");
    check_size(p.torque, n, "torque");
    check_size(p.radius, n, "radius");
    check_size(p.mass, n, "mass");
    check_size(p.inverse_mass, n, "inverse_mass");
    check_size(p.inertia, n, "inertia");
    check_size(p.inverse_inertia, n, "inverse_inertia");
    check_size(p.material, n, "material");
    check_size(p.id, n, "id");
    const auto& ph = c.pair_history;
    check_size(ph.id_b, ph.id_a.size(), "pair_history.id_b");
    check_size(ph.values, ph.id_a.size() * ph.values_per_record, "pair_history.values");
    const auto& wh = c.wall_history;
    check_size(wh.wall_index, wh.particle_id.size(), "wall_history.wall_index");
    check_size(wh.values, wh.particle_id.size() * wh.values_per_record, "wall_history.values");
    const auto& mh = c.mesh_history;
    const std::size_t nm = mh.particle_id.size();
    check_size(mh.mesh, nm, "mesh_history.mesh");
    check_size(mh.triangle, nm, "mesh_history.triangle");
    check_size(mh.patch, nm, "mesh_history.patch");
    check_size(mh.stamp, nm, "mesh_history.stamp");
    check_size(mh.normal, 3 * nm, "mesh_history.normal");
    check_size(mh.values, nm * mh.values_per_record, "mesh_history.values");

    w.put(c.time);
    w.put(c.step);
    w.put(c.next_id);
    w.put_string(c.case_hash);
    w.put<std::uint64_t>(n);
    for (const auto* a : {&p.position, &p.velocity, &p.angular_velocity, &p.force, &p.torque}) w.put_array(*a);
    for (const auto* a : {&p.radius, &p.mass, &p.inverse_mass, &p.inertia, &p.inverse_inertia}) w.put_array(*a);
    w.put_array(p.material);
    w.put_array(p.id);
    w.put(ph.values_per_record);
    w.put<std::uint64_t>(ph.id_a.size());
    w.put_array(ph.id_a);
    w.put_array(ph.id_b);
    w.put_array(ph.values);
    w.put(wh.values_per_record);
    w.put<std::uint64_t>(wh.particle_id.size());
    w.put_array(wh.particle_id);
    w.put_array(wh.wall_index);
    w.put_array(wh.values);
    w.put(mh.values_per_record);
    w.put<std::uint64_t>(nm);
    w.put_array(mh.mesh);
    w.put_array(mh.particle_id);
    w.put_array(mh.triangle);
    w.put_array(mh.patch);
    w.put_array(mh.stamp);
    w.put_array(mh.normal);
    w.put_array(mh.values);
    w.put<std::uint64_t>(c.rng_states.size());
    for (const auto& [k, v] : c.rng_states) {
        w.put_string(k);
        w.put_string(v);
    }
    w.put<std::uint64_t>(c.accumulators.size());
    for (const auto& [k, v] : c.accumulators) {
        w.put_string(k);
        w.put(v);
    }
    w.put<std::uint64_t>(c.arrays.size());
    for (const auto& [k, v] : c.arrays) {
        w.put_string(k);
        w.put<std::uint64_t>(v.size());
        w.put_array(v);
    }
    w.put_string(c.case_text);
}

}  // namespace

namespace {

std::uint64_t fnv1a64_update(std::uint64_t h, const void* data, std::size_t size) {
    const auto* b = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < size; ++i) {
        h ^= b[i];
        h *= 1099511628211ull;
    }
    return h;
}

constexpr std::uint64_t fnv1a64_basis = 14695981039346656037ull;

}  // namespace

std::uint64_t fnv1a64(const void* data, std::size_t size) { return fnv1a64_update(fnv1a64_basis, data, size); }

void write_checkpoint(const std::string& path, const Checkpoint& c) {
    // Header, payload, checksum written piece by piece: besides the Checkpoint itself the memory
    // needed is a few kB, however many particles (the payload is never assembled).
    Writer payload;
    encode_payload(c, payload);
    const std::vector<std::string_view> body = payload.views();
    std::uint64_t sum = fnv1a64_basis;
    for (const std::string_view v : body) sum = fnv1a64_update(sum, v.data(), v.size());
    Writer head;
    head.put_raw(magic, sizeof magic);
    head.put(checkpoint_format_version);
    head.put(endian_probe);
    head.put<std::uint64_t>(payload.size());
    Writer tail;
    tail.put(sum);
    std::vector<std::string_view> pieces = head.views();
    pieces.insert(pieces.end(), body.begin(), body.end());
    for (const std::string_view v : tail.views()) pieces.push_back(v);
    write_file_atomically(path, pieces);
}

namespace {

/// Where the payload of a checkpoint file is, once its magic, byte order, version, length and
/// checksum are checked, and the format version it was written in.
struct Payload {
    const char* data;
    std::uint64_t size;
    std::uint32_t version;
};

Payload verified_payload(const std::string& path, const std::string& bytes) {
    auto fail = [&](const std::string& what, const std::string& fix) -> void {
        throw InputError({path, 0, 0}, "", what, fix);
    };
    const std::string no_fix = "use another checkpoint or restart from scratch";
    if (bytes.size() < header_size + 8 || std::memcmp(bytes.data(), magic, sizeof magic) != 0)
        fail("not a screwdem checkpoint (bad magic or too short: " + std::to_string(bytes.size()) + " bytes)",
             "pass a file written by screwdem (checkpoint_*.ckpt)");
    Reader header(path, bytes.data() + 8, header_size - 8);
    header.section("header");
    const auto version = header.get<std::uint32_t>();
    const auto probe = header.get<std::uint32_t>();
    const auto payload_size = header.get<std::uint64_t>();
    if (probe != endian_probe) fail("checkpoint written on a machine with another byte order", no_fix);
    if (version < 1 || version > checkpoint_format_version)
        fail("unsupported checkpoint format version " + std::to_string(version) + " (this build reads versions 1 to " +
                 std::to_string(checkpoint_format_version) + ")",
             "restart with the screwdem version that wrote it");
    if (payload_size != bytes.size() - header_size - 8)
        fail("truncated or padded checkpoint: header announces " + std::to_string(payload_size) +
                 " payload bytes, file holds " + std::to_string(bytes.size() - std::min(bytes.size(), header_size + 8)),
             no_fix);
    const char* payload = bytes.data() + header_size;
    std::uint64_t stored_sum;
    std::memcpy(&stored_sum, payload + payload_size, 8);
    if (stored_sum != fnv1a64(payload, payload_size)) fail("checkpoint checksum mismatch (file is corrupt)", no_fix);
    return {payload, payload_size, version};
}

/// `per` doubles for each of `n` records, the product checked against overflow first.
void get_records(Reader& r, std::vector<double>& values, std::uint64_t n, std::uint32_t per) {
    if (per != 0 && n > ~std::uint64_t{0} / per) r.fail("record count overflows");
    r.get_array(values, n * per);
}

/// How each history section begins: the values per record, then the record count (returned).
template <class History>
std::uint64_t get_history_head(Reader& r, History& h) {
    h.values_per_record = r.get<std::uint32_t>();
    return r.get<std::uint64_t>();
}

/// A history keyed by two arrays (pair: the two ids; box wall: particle id and wall).
template <class History, class A, class B>
void get_keyed_history(Reader& r, History& h, std::vector<A>& key_a, std::vector<B>& key_b) {
    const auto n = get_history_head(r, h);
    r.get_array(key_a, n);
    r.get_array(key_b, n);
    get_records(r, h.values, n, h.values_per_record);
}

/// The pair, box-wall and (format 2 on) mesh-wall contact histories.
void read_histories(Reader& r, Checkpoint& c, std::uint32_t version) {
    r.section("pair history");
    get_keyed_history(r, c.pair_history, c.pair_history.id_a, c.pair_history.id_b);
    r.section("wall history");
    get_keyed_history(r, c.wall_history, c.wall_history.particle_id, c.wall_history.wall_index);
    if (version >= 2) {
        r.section("mesh history");
        auto& mh = c.mesh_history;
        const auto nm = get_history_head(r, mh);
        r.get_array(mh.mesh, nm);
        r.get_array(mh.particle_id, nm);
        r.get_array(mh.triangle, nm);
        r.get_array(mh.patch, nm);
        r.get_array(mh.stamp, nm);
        get_records(r, mh.normal, nm, 3);
        get_records(r, mh.values, nm, mh.values_per_record);
    }
}

/// The named sections: generator states, accumulators and (format 3 on) arrays and the case text.
void read_named(Reader& r, Checkpoint& c, std::uint32_t version) {
    r.section("rng states");
    const auto nr = r.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < nr; ++i) {
        std::string k = r.get_string();
        c.rng_states[k] = r.get_string();
    }
    r.section("accumulators");
    const auto na = r.get<std::uint64_t>();
    for (std::uint64_t i = 0; i < na; ++i) {
        std::string k = r.get_string();
        c.accumulators[k] = r.get<double>();
    }
    if (version >= 3) {
        r.section("arrays");
        const auto nn = r.get<std::uint64_t>();
        for (std::uint64_t i = 0; i < nn; ++i) {
            std::string k = r.get_string();
            const auto len = r.get<std::uint64_t>();
            r.get_array(c.arrays[k], len);
        }
        r.section("case text");
        c.case_text = r.get_string();
    }
}

}  // namespace

Checkpoint read_checkpoint(const std::string& path) {
    const std::string bytes = read_whole_file(path);
    const Payload payload = verified_payload(path, bytes);
    Checkpoint c;
    Reader r(path, payload.data, payload.size);
    r.section("run");
    c.time = r.get<double>();
    c.step = r.get<std::uint64_t>();
    c.next_id = r.get<std::uint64_t>();
    c.case_hash = r.get_string();
    r.section("particles");
    const auto n = r.get<std::uint64_t>();
    auto& p = c.particles;
    for (auto* a : {&p.position, &p.velocity, &p.angular_velocity, &p.force, &p.torque}) r.get_array(*a, n);
    for (auto* a : {&p.radius, &p.mass, &p.inverse_mass, &p.inertia, &p.inverse_inertia}) r.get_array(*a, n);
    r.get_array(p.material, n);
    r.get_array(p.id, n);
    read_histories(r, c, payload.version);
    read_named(r, c, payload.version);
    if (!r.at_end()) r.fail("unread bytes after the last section");
    return c;
}

std::string rng_state(const std::mt19937_64& rng) {
    std::ostringstream ss;
    ss << rng;
    return ss.str();
}

void restore_rng(std::mt19937_64& rng, const std::string& state) {
    std::istringstream ss(state);
    std::mt19937_64 r;
    ss >> r;
    if (ss.fail()) throw std::invalid_argument("restore_rng: text is not a std::mt19937_64 state");
    rng = r;
}

}  // namespace screwdem::io
