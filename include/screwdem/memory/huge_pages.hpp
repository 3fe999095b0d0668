// Large allocations on transparent huge pages.
//
// Why: at 10^5–10^6 particles the SoA arrays, the neighbour list and its contact history span
// hundreds of MB; with 4 KiB pages every cell-to-cell jump of the pair loop is a TLB miss (the
// second-level TLB covers ~8 MB). Debian's kernels ship THP in "madvise" mode, so memory gets
// 2 MiB pages only when the program asks. src/memory/huge_pages.cpp replaces the global
// operator new: a request of at least kHugePageThreshold bytes is aligned to 2 MiB and marked
// madvise(MADV_HUGEPAGE); smaller ones go to malloc unchanged. Memory is always released with
// free(), so the replacement is transparent to every container.
//
// Set the environment variable SCREWDEM_HUGE_PAGES=0 to switch it off (read once, at the first
// large allocation). It is linked into the screwdem executable, the tests and the benchmarks.
#pragma once
#include <cstddef>

namespace screwdem::memory {

inline constexpr std::size_t kHugePageBytes = std::size_t{2} << 20;   // x86-64 / arm64 THP size
inline constexpr std::size_t kHugePageThreshold = kHugePageBytes;       // smaller: plain malloc

// True when the replacement operator new is linked in and huge pages were not switched off.
bool huge_pages_enabled();

}  // namespace screwdem::memory
