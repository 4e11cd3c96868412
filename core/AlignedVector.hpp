#pragma once
// std::vector with 64-byte aligned storage: SIMD loads of particle and pair arrays start on
// a cache line, and a false-sharing boundary never splits a SIMD batch. Large arrays get
// huge pages (below).
#include <sys/mman.h>

#include <cstddef>
#include <cstdint>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace grains {

inline constexpr std::size_t kCacheLine = 64;

// Arrays of at least 2 MiB start on a 2 MiB boundary and their whole 2 MiB pages are
// offered to the kernel as transparent huge pages (Debian's default is "on request"): a
// step walks ~25 such arrays at once and gathers from several, and with 4 KiB pages their
// translations miss the TLB. 409,600 and 1,638,400 disks at rest: 6% and 8% faster per
// step; the resident size is unchanged (the partial last page keeps small pages).
inline constexpr std::size_t kHugePage = std::size_t{2} << 20;

inline std::align_val_t alignmentFor(std::size_t bytes) {
    return std::align_val_t{bytes >= kHugePage ? kHugePage : kCacheLine};
}

// Makes the whole pages of [p, p + bytes) resident and writable in one system call
// (MADV_POPULATE_WRITE, Linux 5.14), for memory about to be written in full: a list
// rebuild's fresh arrays, where each 4 KiB page's first touch otherwise traps on its own
// (~4 us a fault on this machine's hypervisor; 88,000 of them in 200 steps of the relax
// scene at 409,600 disks). Contents are kept. Nothing below 1 MiB (the heap, mostly
// resident already); false where nothing was done (small, or a kernel without the call:
// the writes then fault the pages in as before).
inline bool prefaultBytesForWrite(const void* p, std::size_t bytes) {
#if defined(__linux__)
    constexpr int kPopulateWrite = 23;  // MADV_POPULATE_WRITE, absent from older headers
    constexpr std::uintptr_t kPage = 4096;
    if (bytes < (std::size_t{1} << 20)) return false;
    const auto first = (reinterpret_cast<std::uintptr_t>(p) + kPage - 1) & ~(kPage - 1);
    const auto last = (reinterpret_cast<std::uintptr_t>(p) + bytes) & ~(kPage - 1);
    return last > first &&
           madvise(reinterpret_cast<void*>(first), last - first, kPopulateWrite) == 0;
#else
    (void)p, (void)bytes;
    return false;
#endif
}

// The first `count` elements' storage of v (its capacity must hold them).
template <class V>
bool prefaultForWrite(const V& v, std::size_t count) {
    return prefaultBytesForWrite(v.data(), count * sizeof(typename V::value_type));
}

// Room for n elements in v, its pages resident (fresh memory about to be written in full).
template <class V>
void reserveResident(V& v, std::size_t n) {
    v.reserve(n);
    prefaultForWrite(v, n);
}

// Room for n elements in v, whose old values need not be kept (v is left empty): a growth
// allocates afresh, `slack` elements roomier, instead of copying the old ones over; a
// shrink keeps the storage for the next growth.
template <class V>
void reserveDiscarding(V& v, std::size_t n, std::size_t slack) {
    v.clear();
    if (v.capacity() >= n) return;
    V().swap(v);
    v.reserve(n + slack);
}

// The same, then n elements (default-initialised for an AlignedBuffer: unwritten).
template <class V>
void resizeDiscarding(V& v, std::size_t n, std::size_t slack) {
    reserveDiscarding(v, n, slack);
    v.resize(n);
}

template <class T>
struct AlignedAllocator {
    using value_type = T;
    AlignedAllocator() noexcept = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) {
        const std::size_t bytes = n * sizeof(T);
        void* p = ::operator new(bytes, alignmentFor(bytes));
#if defined(MADV_HUGEPAGE)
        if (bytes >= kHugePage) madvise(p, bytes & ~(kHugePage - 1), MADV_HUGEPAGE);
#endif
        return static_cast<T*>(p);
    }
    void deallocate(T* p, std::size_t n) noexcept {
        ::operator delete(p, alignmentFor(n * sizeof(T)));
    }
    template <class U>
    bool operator==(const AlignedAllocator<U>&) const noexcept {
        return true;
    }
};

template <class T>
using AlignedVector = std::vector<T, AlignedAllocator<T>>;

// AlignedAllocator whose value-less construct default-initialises: resize(n) and the size
// constructor leave new elements of trivial types unwritten. For arrays that are written in
// full right after, by several threads: no serial zero-fill pass before them, and each
// page is first touched (and faulted in) by the thread that writes it.
template <class T>
struct DefaultInitAllocator : AlignedAllocator<T> {
    template <class U>
    struct rebind {
        using other = DefaultInitAllocator<U>;
    };
    DefaultInitAllocator() noexcept = default;
    template <class U>
    DefaultInitAllocator(const DefaultInitAllocator<U>&) noexcept {}
    template <class U>
    void construct(U* p) noexcept(std::is_nothrow_default_constructible_v<U>) {
        ::new (static_cast<void*>(p)) U;
    }
    template <class U, class... Args>
    void construct(U* p, Args&&... args) {
        ::new (static_cast<void*>(p)) U(std::forward<Args>(args)...);
    }
};

template <class T>
using AlignedBuffer = std::vector<T, DefaultInitAllocator<T>>;

}  // namespace grains
