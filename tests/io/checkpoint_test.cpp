#include <gtest/gtest.h>

#include "test_dirs.hpp"

#include <unistd.h>

#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <random>

#include "screwdem/core/error.hpp"
#include "screwdem/io/checkpoint.hpp"

using namespace screwdem;
using namespace screwdem::io;

namespace {

/// A double from 64 random bits: covers subnormals, negative zero, NaN payloads and infinities.
double random_bits(std::mt19937_64& g) {
    const std::uint64_t u = g();
    double d;
    std::memcpy(&d, &u, 8);
    return d;
}

Checkpoint make_checkpoint(std::size_t n) {
    std::mt19937_64 g(42);
    Checkpoint c;
    c.time = 0.1 + 0.2;  // not exactly 0.3: the bits must survive
    c.step = 123456789012ull;
    c.next_id = n + 17;
    c.case_hash = "sha256:0123abcd";
    auto& p = c.particles;
    for (std::size_t i = 0; i < n; ++i) {
        p.add(1000 + i, {random_bits(g), random_bits(g), random_bits(g)}, {1e-3 * i, -0.5, 0.25}, {0.1, 0.2, 0.3},
              1e-3 * (1.0 + std::sqrt(static_cast<double>(i))), 2500.0, static_cast<std::uint32_t>(i % 3));
        p.force.back() = {random_bits(g), random_bits(g), random_bits(g)};
        p.torque.back() = {random_bits(g), -0.0, std::numeric_limits<double>::denorm_min()};
    }
    c.pair_history.values_per_record = 6;
    for (std::size_t k = 0; k < 2 * n; ++k) {
        c.pair_history.id_a.push_back(1000 + k % n);
        c.pair_history.id_b.push_back(1000 + (k * 7 + 1) % n);
        for (int j = 0; j < 6; ++j) c.pair_history.values.push_back(random_bits(g));
    }
    c.wall_history.values_per_record = 3;
    for (std::size_t k = 0; k < n / 2; ++k) {
        c.wall_history.particle_id.push_back(1000 + k);
        c.wall_history.wall_index.push_back(static_cast<std::uint32_t>(k % 4));
        for (int j = 0; j < 3; ++j) c.wall_history.values.push_back(random_bits(g));
    }
    c.mesh_history.values_per_record = 6;
    for (std::size_t k = 0; k < n / 3; ++k) {
        c.mesh_history.mesh.push_back(static_cast<std::uint32_t>(k % 2));
        c.mesh_history.particle_id.push_back(1000 + k);
        c.mesh_history.triangle.push_back(static_cast<std::uint32_t>(17 * k));
        c.mesh_history.patch.push_back(static_cast<std::uint32_t>(k % 5));
        c.mesh_history.stamp.push_back(1234567 + k);
        for (int j = 0; j < 3; ++j) c.mesh_history.normal.push_back(random_bits(g));
        for (int j = 0; j < 6; ++j) c.mesh_history.values.push_back(random_bits(g));
    }
    std::mt19937_64 insertion(7);
    for (int i = 0; i < 1000; ++i) insertion();
    c.rng_states["insertion"] = rng_state(insertion);
    c.rng_states["jitter"] = rng_state(std::mt19937_64(99));
    c.accumulators["removed_mass"] = 1.0 / 7.0;
    c.accumulators["inserted_mass"] = 1e-310;
    return c;
}

template <class T>
bool same_bits(const std::vector<T>& a, const std::vector<T>& b) {
    return a.size() == b.size() && (a.empty() || std::memcmp(a.data(), b.data(), a.size() * sizeof(T)) == 0);
}

std::string read_bytes(const std::filesystem::path& p) {
    std::ifstream in(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(in), {}};
}
void write_bytes(const std::filesystem::path& p, const std::string& s) {
    std::ofstream(p, std::ios::binary | std::ios::trunc) << s;
}

/// Message of the InputError thrown by read_checkpoint (empty if none was thrown).
std::string read_error(const std::filesystem::path& p) {
    try {
        read_checkpoint(p.string());
    } catch (const InputError& e) {
        return e.what();
    }
    return {};
}

}  // namespace

TEST(Checkpoint, RoundTripIsBitExact) {
    const auto dir = fresh_dir("ckpt");
    const auto path = dir / "checkpoint.ckpt";
    const Checkpoint c = make_checkpoint(257);
    write_checkpoint(path.string(), c);
    const Checkpoint r = read_checkpoint(path.string());

    EXPECT_EQ(std::memcmp(&c.time, &r.time, 8), 0);
    EXPECT_EQ(r.step, c.step);
    EXPECT_EQ(r.next_id, c.next_id);
    EXPECT_EQ(r.case_hash, c.case_hash);
    const auto& a = c.particles;
    const auto& b = r.particles;
    EXPECT_TRUE(same_bits(a.position, b.position));
    EXPECT_TRUE(same_bits(a.velocity, b.velocity));
    EXPECT_TRUE(same_bits(a.angular_velocity, b.angular_velocity));
    EXPECT_TRUE(same_bits(a.force, b.force));
    EXPECT_TRUE(same_bits(a.torque, b.torque));
    EXPECT_TRUE(same_bits(a.radius, b.radius));
    EXPECT_TRUE(same_bits(a.mass, b.mass));
    EXPECT_TRUE(same_bits(a.inverse_mass, b.inverse_mass));
    EXPECT_TRUE(same_bits(a.inertia, b.inertia));
    EXPECT_TRUE(same_bits(a.inverse_inertia, b.inverse_inertia));
    EXPECT_TRUE(same_bits(a.material, b.material));
    EXPECT_TRUE(same_bits(a.id, b.id));
    EXPECT_EQ(r.pair_history.values_per_record, 6u);
    EXPECT_TRUE(same_bits(c.pair_history.id_a, r.pair_history.id_a));
    EXPECT_TRUE(same_bits(c.pair_history.id_b, r.pair_history.id_b));
    EXPECT_TRUE(same_bits(c.pair_history.values, r.pair_history.values));
    EXPECT_EQ(r.wall_history.values_per_record, 3u);
    EXPECT_TRUE(same_bits(c.wall_history.particle_id, r.wall_history.particle_id));
    EXPECT_TRUE(same_bits(c.wall_history.wall_index, r.wall_history.wall_index));
    EXPECT_TRUE(same_bits(c.wall_history.values, r.wall_history.values));
    ASSERT_EQ(r.mesh_history.values_per_record, 6u);
    ASSERT_GT(c.mesh_history.particle_id.size(), 0u);
    EXPECT_TRUE(same_bits(c.mesh_history.mesh, r.mesh_history.mesh));
    EXPECT_TRUE(same_bits(c.mesh_history.particle_id, r.mesh_history.particle_id));
    EXPECT_TRUE(same_bits(c.mesh_history.triangle, r.mesh_history.triangle));
    EXPECT_TRUE(same_bits(c.mesh_history.patch, r.mesh_history.patch));
    EXPECT_TRUE(same_bits(c.mesh_history.stamp, r.mesh_history.stamp));
    EXPECT_TRUE(same_bits(c.mesh_history.normal, r.mesh_history.normal));
    EXPECT_TRUE(same_bits(c.mesh_history.values, r.mesh_history.values));
    EXPECT_EQ(r.accumulators, c.accumulators);
    EXPECT_EQ(r.rng_states, c.rng_states);

    // The restored generator continues the original stream exactly.
    std::mt19937_64 original(7);
    for (int i = 0; i < 1000; ++i) original();
    std::mt19937_64 restored;
    restore_rng(restored, r.rng_states.at("insertion"));
    for (int i = 0; i < 100; ++i) ASSERT_EQ(restored(), original());

    // Only the checkpoint itself is in the folder (the temporary was renamed).
    int files = 0;
    for (const auto& e : std::filesystem::directory_iterator(dir)) files += e.is_regular_file();
    EXPECT_EQ(files, 1);
    std::filesystem::remove_all(dir);
}

TEST(Checkpoint, EmptyStateRoundTrips) {
    const auto dir = fresh_dir("ckpt_empty");
    const auto path = dir / "c.ckpt";
    write_checkpoint(path.string(), Checkpoint{});
    const Checkpoint r = read_checkpoint(path.string());
    EXPECT_EQ(r.particles.size(), 0u);
    EXPECT_TRUE(r.rng_states.empty());
    std::filesystem::remove_all(dir);
}

TEST(Checkpoint, CorruptTruncatedAndForeignFilesAreInputErrors) {
    const auto dir = fresh_dir("ckpt_bad");
    const auto good = dir / "good.ckpt";
    write_checkpoint(good.string(), make_checkpoint(50));
    const std::string bytes = read_bytes(good);

    // Every single flipped bit anywhere in the payload or checksum is detected (sampled bytes).
    const auto flipped = dir / "flipped.ckpt";
    for (std::size_t pos = 24; pos < bytes.size(); pos += 331) {
        std::string b = bytes;
        b[pos] = static_cast<char>(b[pos] ^ 0x10);
        write_bytes(flipped, b);
        const std::string e = read_error(flipped);
        ASSERT_NE(e.find("checksum mismatch"), std::string::npos) << "byte " << pos << ": " << e;
        EXPECT_NE(e.find(flipped.string()), std::string::npos);
    }
    // Truncation at any length is detected.
    const auto cut = dir / "cut.ckpt";
    for (std::size_t len : {std::size_t{0}, std::size_t{5}, std::size_t{30}, bytes.size() / 2, bytes.size() - 1}) {
        write_bytes(cut, bytes.substr(0, len));
        const std::string e = read_error(cut);
        EXPECT_FALSE(e.empty()) << "length " << len;
        EXPECT_NE(e.find(cut.string()), std::string::npos) << e;
        if (len >= 32) {
            EXPECT_NE(e.find("truncated"), std::string::npos) << e;
        }
    }
    // A future format version is refused by name.
    std::string v2 = bytes;
    const std::uint32_t version = checkpoint_format_version + 1;
    std::memcpy(v2.data() + 8, &version, 4);
    const auto future = dir / "future.ckpt";
    write_bytes(future, v2);
    EXPECT_NE(read_error(future).find("unsupported checkpoint format version " + std::to_string(version)),
              std::string::npos);
    // Not a checkpoint at all.
    const auto text = dir / "notes.txt";
    write_bytes(text, "this is a text file that is long enough to have a header\n");
    EXPECT_NE(read_error(text).find("not a screwdem checkpoint"), std::string::npos);
    // Missing file.
    EXPECT_NE(read_error(dir / "missing.ckpt").find("cannot open"), std::string::npos);
    std::filesystem::remove_all(dir);
}

TEST(Checkpoint, VersionOneFilesWithoutMeshHistoryAreStillRead) {
    // Build a version-1 file the way version 1 wrote it: the same payload without the mesh-history
    // section (an empty section is its uint32 K and uint64 count; K is set to a marker to find it).
    Checkpoint c = make_checkpoint(40);
    c.mesh_history = {};
    c.mesh_history.values_per_record = 0xA5C3E1F7u;
    const auto dir = fresh_dir("ckpt_v1");
    const auto path = dir / "v2.ckpt";
    write_checkpoint(path.string(), c);
    std::string bytes = read_bytes(path);
    const std::uint32_t marker = 0xA5C3E1F7u;
    std::string needle(reinterpret_cast<const char*>(&marker), 4);
    needle.append(8, '\0');
    const std::size_t at = bytes.find(needle, 24);
    ASSERT_NE(at, std::string::npos);
    ASSERT_EQ(bytes.find(needle, at + 1), std::string::npos) << "marker not unique";
    bytes.erase(at, needle.size());
    // Version 3 appended the named arrays and the case text (both empty here: the uint64 array
    // count 0 and the uint64 text length 0, just before the checksum).
    ASSERT_EQ(bytes.substr(bytes.size() - 24, 16), std::string(16, '\0'));
    bytes.erase(bytes.size() - 24, 16);
    const std::uint32_t v1 = 1;
    std::memcpy(bytes.data() + 8, &v1, 4);
    const std::uint64_t payload = bytes.size() - 24 - 8;
    std::memcpy(bytes.data() + 16, &payload, 8);
    const std::uint64_t sum = fnv1a64(bytes.data() + 24, payload);
    std::memcpy(bytes.data() + 24 + payload, &sum, 8);
    const auto old = dir / "v1.ckpt";
    write_bytes(old, bytes);
    const Checkpoint r = read_checkpoint(old.string());
    EXPECT_TRUE(r.mesh_history.particle_id.empty());
    EXPECT_EQ(r.mesh_history.values_per_record, 0u);
    EXPECT_TRUE(same_bits(c.wall_history.values, r.wall_history.values));
    EXPECT_EQ(r.accumulators, c.accumulators);
    EXPECT_EQ(r.rng_states, c.rng_states);
    std::filesystem::remove_all(dir);
}

TEST(Checkpoint, InconsistentArraysAreRefusedBeforeWriting) {
    Checkpoint c = make_checkpoint(4);
    c.pair_history.values.pop_back();
    const auto dir = fresh_dir("ckpt_inconsistent");
    EXPECT_THROW(write_checkpoint((dir / "x.ckpt").string(), c), std::invalid_argument);
    EXPECT_FALSE(std::filesystem::exists(dir / "x.ckpt"));
    std::filesystem::remove_all(dir);
}

TEST(Checkpoint, Fnv1aMatchesPublishedTestVectors) {
    // Test vectors from the FNV reference (Landon Curt Noll, isthe.com/chongo/tech/comp/fnv).
    EXPECT_EQ(fnv1a64("", 0), 0xcbf29ce484222325ull);
    EXPECT_EQ(fnv1a64("a", 1), 0xaf63dc4c8601ec8cull);
    EXPECT_EQ(fnv1a64("foobar", 6), 0x85944171f73967e8ull);
}

TEST(Checkpoint, CaseTextRoundTripsAndVersionTwoFilesReadWithoutIt) {
    Checkpoint c = make_checkpoint(10);
    c.case_text = "[time]\nend_time = 1.0\n[content_hashes]\n\"mesh.0\" = \"fnv1a64:0123456789abcdef (12 bytes)\"\n";
    const auto dir = fresh_dir("ckpt_v3");
    write_checkpoint((dir / "v3.ckpt").string(), c);
    EXPECT_EQ(read_checkpoint((dir / "v3.ckpt").string()).case_text, c.case_text);
    // Version 2: the same payload without the named arrays and the case-text string (both empty:
    // their two uint64 counts just before the checksum).
    c.case_text.clear();
    c.arrays.clear();
    write_checkpoint((dir / "v3empty.ckpt").string(), c);
    std::string bytes = read_bytes(dir / "v3empty.ckpt");
    ASSERT_EQ(bytes.substr(bytes.size() - 24, 16), std::string(16, '\0'));
    bytes.erase(bytes.size() - 24, 16);
    const std::uint32_t v2 = 2;
    std::memcpy(bytes.data() + 8, &v2, 4);
    const std::uint64_t payload = bytes.size() - 24 - 8;
    std::memcpy(bytes.data() + 16, &payload, 8);
    const std::uint64_t sum = fnv1a64(bytes.data() + 24, payload);
    std::memcpy(bytes.data() + 24 + payload, &sum, 8);
    write_bytes(dir / "v2.ckpt", bytes);
    const Checkpoint r = read_checkpoint((dir / "v2.ckpt").string());
    EXPECT_TRUE(r.case_text.empty());
    EXPECT_EQ(r.accumulators, c.accumulators);
    std::filesystem::remove_all(dir);
}
