// SPDX-License-Identifier: Apache-2.0
// BigVector (core/big_vector.hpp): large allocations 2 MiB-aligned and marked for huge pages,
// small ones aligned as their type needs, and the vector behaving as a std::vector.
#include "core/big_vector.hpp"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>
#include <numeric>
#include <sstream>
#include <string>

#include "core/state.hpp"

namespace pdem {
namespace {

// The VmFlags line of the mapping in /proc/self/smaps that holds address a ("" if none).
std::string vm_flags_of(const void* a) {
  std::ifstream f("/proc/self/smaps");
  const auto x = reinterpret_cast<std::uintptr_t>(a);
  std::string line;
  bool inside = false;
  while (std::getline(f, line)) {
    // A mapping's header: "start-end perms offset dev inode [path]" (hex addresses).
    const auto dash = line.find('-');
    const auto space = line.find(' ');
    if (dash != std::string::npos && space != std::string::npos && dash < space &&
        line.find_first_not_of("0123456789abcdef") == dash) {
      const std::uintptr_t lo = std::stoull(line.substr(0, dash), nullptr, 16);
      const std::uintptr_t hi = std::stoull(line.substr(dash + 1, space - dash - 1), nullptr, 16);
      inside = lo <= x && x < hi;
      continue;
    }
    if (inside && line.rfind("VmFlags:", 0) == 0) return line;
  }
  return "";
}

TEST(BigVector, LargeArraysAreHugePageAlignedAndMarked) {
  BigVector<Vec3> v(400000);  // 9.6 MB, a 4e5-particle position array
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(v.data()) % k_huge_page, 0u);
  for (std::size_t i = 0; i < v.size(); ++i) v[i] = Vec3{double(i), 0.0, -double(i)};
  EXPECT_EQ(v[399999].x, 399999.0);
  const std::string mode = huge_page_mode();
  std::ifstream smaps("/proc/self/smaps");
  if (!smaps || mode == "unavailable") GTEST_SKIP() << "no /proc/self/smaps or no THP here";
  // madvise(MADV_HUGEPAGE) shows as the mapping's "hg" flag whatever the kernel then does.
  const std::string flags = vm_flags_of(v.data());
  ASSERT_FALSE(flags.empty()) << "no mapping found for the array";
  std::istringstream words(flags.substr(8));
  bool hg = false;
  for (std::string w; words >> w;) hg |= w == "hg";
  EXPECT_TRUE(hg) << flags << " (THP mode " << mode << ")";
}

TEST(BigVector, SmallArraysKeepTheirTypesAlignment) {
  for (std::size_t n : {1u, 3u, 17u, 1000u}) {
    BigVector<BodyRecord> b(n);  // alignas(32): the block kernel's aligned loads
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(b.data()) % alignof(BodyRecord), 0u) << n;
    BigVector<double> d(n);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(d.data()) % alignof(double), 0u) << n;
  }
}

TEST(BigVector, GrowsCopiesAndSwapsAsAVector) {
  BigVector<std::uint32_t> a;
  for (std::uint32_t i = 0; i < 1u << 20; ++i) a.push_back(i);  // crosses 2 MiB while growing
  BigVector<std::uint32_t> b = a;
  EXPECT_EQ(std::accumulate(b.begin(), b.end(), std::uint64_t{0}),
            (std::uint64_t{1} << 20) * ((std::uint64_t{1} << 20) - 1) / 2);
  BigVector<std::uint32_t> c(5, 7u);
  c.swap(b);
  EXPECT_EQ(c.size(), std::size_t{1} << 20);
  EXPECT_EQ(b.size(), 5u);
  EXPECT_EQ(b[4], 7u);
  b.shrink_to_fit();
  b.clear();
  EXPECT_TRUE(b.empty());
}

}  // namespace
}  // namespace pdem
