// The replacement operator new (src/memory/huge_pages.cpp): large blocks 2 MiB-aligned and advised
// for transparent huge pages, small ones untouched, every form freeing correctly.
#include "screwdem/memory/huge_pages.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <memory>
#include <new>
#include <sstream>
#include <string>
#include <vector>

namespace {

using screwdem::memory::kHugePageBytes;

// VmFlags of the mapping of /proc/self/smaps that contains address p ("" if none).
std::string vm_flags_of(const void* p) {
    const auto a = reinterpret_cast<std::uintptr_t>(p);
    std::ifstream smaps("/proc/self/smaps");
    std::string line;
    bool inside = false;
    while (std::getline(smaps, line)) {
        std::uintptr_t lo = 0, hi = 0;
        char dash = 0;
        std::istringstream head(line);
        if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
            inside = lo <= a && a < hi;
            continue;
        }
        if (inside && line.rfind("VmFlags:", 0) == 0) return line;
    }
    return "";
}

bool kernel_has_thp() { return std::ifstream("/sys/kernel/mm/transparent_hugepage/enabled").good(); }

TEST(HugePages, EnabledUnlessSwitchedOff) {
    // ctest does not set SCREWDEM_HUGE_PAGES; if a developer did, this says so instead of failing.
    if (std::getenv("SCREWDEM_HUGE_PAGES")) GTEST_SKIP() << "SCREWDEM_HUGE_PAGES is set";
    EXPECT_TRUE(screwdem::memory::huge_pages_enabled());
}

TEST(HugePages, LargeVectorIsAlignedAndAdvised) {
    if (!screwdem::memory::huge_pages_enabled()) GTEST_SKIP() << "switched off";
    std::vector<double> v(3 * kHugePageBytes / sizeof(double), 1.0);   // 6 MiB
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % kHugePageBytes, 0u);
    if (!kernel_has_thp()) GTEST_SKIP() << "kernel without transparent huge pages";
    const std::string flags = vm_flags_of(v.data());
    ASSERT_FALSE(flags.empty()) << "no mapping found for the block";
    EXPECT_NE(flags.find(" hg"), std::string::npos) << flags;
    double sum = 0;
    for (double x : v) sum += x;
    EXPECT_EQ(sum, static_cast<double>(v.size()));
}

TEST(HugePages, EveryFormAllocatesAndFrees) {
    // Array, nothrow and sized forms, large and small; each block written end to end, then freed
    // (the sanitizer build checks the pairing).
    for (std::size_t bytes : {std::size_t{24}, std::size_t{4096}, kHugePageBytes, 5 * kHugePageBytes + 8}) {
        auto* a = new char[bytes];
        a[0] = 1;
        a[bytes - 1] = 2;
        delete[] a;
        void* b = ::operator new(bytes, std::nothrow);
        ASSERT_NE(b, nullptr);
        static_cast<char*>(b)[bytes - 1] = 3;
        ::operator delete(b, std::nothrow);
        void* c = ::operator new(bytes);
        static_cast<char*>(c)[bytes - 1] = 4;
        if (bytes >= screwdem::memory::kHugePageThreshold && screwdem::memory::huge_pages_enabled()) {
            EXPECT_EQ(reinterpret_cast<std::uintptr_t>(c) % kHugePageBytes, 0u);
        }
        ::operator delete(c, bytes);
    }
    auto big = std::make_unique<double[]>(kHugePageBytes);   // 16 MiB through operator new[]
    big[kHugePageBytes - 1] = 1.0;
    EXPECT_EQ(big[kHugePageBytes - 1], 1.0);
}

}  // namespace
