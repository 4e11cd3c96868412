// AlignedVector / AlignedBuffer: the alignment SIMD loads and huge pages rely on, and the
// prefault that list rebuilds use: pages resident afterwards, contents untouched.
#include <gtest/gtest.h>
#include <sys/mman.h>
#include <unistd.h>

#include <cstdint>
#include <vector>

#include "core/AlignedVector.hpp"

namespace grains {
namespace {

std::uintptr_t address(const void* p) {
    return reinterpret_cast<std::uintptr_t>(p);
}

// Resident pages among the whole pages of v's first `count` elements (mincore).
template <class V>
std::size_t residentPages(const V& v, std::size_t count, std::size_t& pages) {
    const auto page = static_cast<std::uintptr_t>(sysconf(_SC_PAGESIZE));
    const std::uintptr_t first = (address(v.data()) + page - 1) & ~(page - 1);
    const std::uintptr_t last = (address(v.data() + count)) & ~(page - 1);
    pages = (last - first) / page;
    std::vector<unsigned char> in(pages);
    EXPECT_EQ(mincore(reinterpret_cast<void*>(first), last - first, in.data()), 0);
    std::size_t resident = 0;
    for (unsigned char c : in) resident += c & 1;
    return resident;
}

TEST(AlignedVector, SmallArraysStartOnACacheLineLargeOnesOnAHugePage) {
    AlignedVector<double> small(100), large(kHugePage / sizeof(double) + 1);
    AlignedBuffer<std::int32_t> buffer(1000);
    EXPECT_EQ(address(small.data()) % kCacheLine, 0u);
    EXPECT_EQ(address(buffer.data()) % kCacheLine, 0u);
    EXPECT_EQ(address(large.data()) % kHugePage, 0u);
}

TEST(AlignedVector, PrefaultMakesAFreshBufferResident) {
    AlignedBuffer<double> fresh;
    const std::size_t count = (std::size_t{8} << 20) / sizeof(double);  // 8 MiB, never written
    fresh.reserve(count);
    if (!prefaultForWrite(fresh, count)) GTEST_SKIP() << "no MADV_POPULATE_WRITE here";
    std::size_t pages = 0;
    EXPECT_EQ(residentPages(fresh, count, pages), pages);
    EXPECT_GT(pages, 0u);
}

TEST(AlignedVector, PrefaultKeepsContentsAndSkipsSmallBuffers) {
    AlignedBuffer<std::int32_t> written((std::size_t{3} << 20) / sizeof(std::int32_t) + 7);
    for (std::size_t i = 0; i < written.size(); ++i) written[i] = static_cast<std::int32_t>(i);
    prefaultForWrite(written, written.size());
    bool same = true;
    for (std::size_t i = 0; i < written.size(); ++i)
        same = same && written[i] == static_cast<std::int32_t>(i);
    EXPECT_TRUE(same);
    AlignedBuffer<double> small(1000);
    EXPECT_FALSE(prefaultForWrite(small, small.size()));  // below 1 MiB: left to the writes
}

}  // namespace
}  // namespace grains
