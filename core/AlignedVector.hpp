#pragma once
// std::vector with 64-byte aligned storage: SIMD loads of particle and pair arrays start on
// a cache line, and a false-sharing boundary never splits a SIMD batch.
#include <cstddef>
#include <new>
#include <type_traits>
#include <utility>
#include <vector>

namespace grains {

inline constexpr std::size_t kCacheLine = 64;

template <class T>
struct AlignedAllocator {
    using value_type = T;
    AlignedAllocator() noexcept = default;
    template <class U>
    AlignedAllocator(const AlignedAllocator<U>&) noexcept {}
    T* allocate(std::size_t n) {
        return static_cast<T*>(::operator new (n * sizeof(T), std::align_val_t{kCacheLine}));
    }
    void deallocate(T* p, std::size_t) noexcept {
        ::operator delete (p, std::align_val_t{kCacheLine});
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
