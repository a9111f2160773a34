// SPDX-License-Identifier: Apache-2.0
// Storage for the engine's large per-particle and per-pair arrays (Particles, PairList,
// WallList): a std::vector whose allocations of 2 MiB or more are aligned to 2 MiB and marked
// for transparent huge pages (Linux madvise MADV_HUGEPAGE; THP in "madvise" mode, Debian's
// default, gives huge pages only to memory marked so). The pair loop gathers each pair's
// partner data from arrays of tens to hundreds of MB at large N; with 4 KiB pages most of those
// loads also miss the TLB. Where THP is "always" the kernel gives huge pages without the advice
// (the alignment still lets an array start on one); where it is "never", or off Linux, only the
// alignment remains.
#pragma once

#include <cstddef>
#include <cstdlib>
#include <new>
#include <string>
#include <vector>

#if defined(__linux__)
#include <sys/mman.h>
#endif

namespace pdem {

inline constexpr std::size_t k_huge_page = std::size_t{2} << 20;

template <class T>
struct BigAllocator {
  using value_type = T;
  BigAllocator() noexcept = default;
  template <class U>
  BigAllocator(const BigAllocator<U>&) noexcept {}

  T* allocate(std::size_t n) {
    if (n > static_cast<std::size_t>(-1) / sizeof(T)) throw std::bad_array_new_length();
    const std::size_t bytes = n * sizeof(T);
    void* ptr = nullptr;
    if (bytes >= k_huge_page) {
      const std::size_t rounded = (bytes + k_huge_page - 1) / k_huge_page * k_huge_page;
      ptr = std::aligned_alloc(k_huge_page, rounded);
#if defined(__linux__) && defined(MADV_HUGEPAGE)
      // Before the first touch, so that the pages are faulted in huge (advice only: a kernel
      // without THP ignores it, and failure changes nothing but the page size).
      if (ptr != nullptr) (void)madvise(ptr, rounded, MADV_HUGEPAGE);
#endif
    } else if constexpr (alignof(T) > alignof(std::max_align_t)) {
      ptr = std::aligned_alloc(alignof(T), (bytes + alignof(T) - 1) / alignof(T) * alignof(T));
    } else {
      ptr = std::malloc(bytes > 0 ? bytes : 1);
    }
    if (ptr == nullptr) throw std::bad_alloc();
    return static_cast<T*>(ptr);
  }
  void deallocate(T* p, std::size_t) noexcept {
    std::free(p);
  }

  template <class U>
  bool operator==(const BigAllocator<U>&) const noexcept {
    return true;
  }
};

template <class T>
using BigVector = std::vector<T, BigAllocator<T>>;

// The system's transparent-huge-page mode as the kernel reports it (run.json's
// "transparent_huge_pages"): "madvise" or "always" (BigVector gets huge pages), "never", or
// "unavailable" (not Linux, or no THP).
std::string huge_page_mode();

}  // namespace pdem
