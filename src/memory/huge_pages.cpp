// Replacement of the global operator new/delete that puts large blocks on transparent huge pages
// (see include/screwdem/memory/huge_pages.hpp for why). Only the size-taking forms are replaced; the
// std::align_val_t forms keep the library's aligned_alloc + free, which is compatible because every
// form here releases with free().
#include "screwdem/memory/huge_pages.hpp"

#include <cstdlib>
#include <cstring>
#include <new>

#include <sys/mman.h>

namespace screwdem::memory {

bool huge_pages_enabled() {
    // Function-local static: initialised on first use, thread-safe, allocates nothing.
    static const bool enabled = [] {
        const char* v = std::getenv("SCREWDEM_HUGE_PAGES");
        return !(v && (std::strcmp(v, "0") == 0 || std::strcmp(v, "off") == 0));
    }();
    return enabled;
}

}  // namespace screwdem::memory

namespace {

void* allocate(std::size_t bytes) {
    using namespace screwdem::memory;
    if (bytes == 0) bytes = 1;
    for (;;) {
        void* p = nullptr;
        if (bytes >= kHugePageThreshold && huge_pages_enabled()) {
            if (posix_memalign(&p, kHugePageBytes, bytes) != 0) p = nullptr;
            // Advice only: if the kernel has THP off, madvise fails and 4 KiB pages are used.
            if (p) madvise(p, bytes, MADV_HUGEPAGE);
        } else {
            p = std::malloc(bytes);
        }
        if (p) return p;
        std::new_handler handler = std::get_new_handler();
        if (!handler) throw std::bad_alloc();
        handler();
    }
}

void* allocate_nothrow(std::size_t bytes) noexcept {
    try {
        return allocate(bytes);
    } catch (...) {
        return nullptr;
    }
}

}  // namespace

void* operator new(std::size_t bytes) { return allocate(bytes); }
void* operator new[](std::size_t bytes) { return allocate(bytes); }
void* operator new(std::size_t bytes, const std::nothrow_t&) noexcept { return allocate_nothrow(bytes); }
void* operator new[](std::size_t bytes, const std::nothrow_t&) noexcept { return allocate_nothrow(bytes); }
void operator delete(void* p) noexcept { std::free(p); }
void operator delete[](void* p) noexcept { std::free(p); }
void operator delete(void* p, std::size_t) noexcept { std::free(p); }
void operator delete[](void* p, std::size_t) noexcept { std::free(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { std::free(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { std::free(p); }
