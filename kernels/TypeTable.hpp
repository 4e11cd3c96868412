#pragma once
// The constants of each particle type, for the force sum. In the paper's scenes a type
// fixes a disk's radius, mass, 1/m and 1/I (bidisperse: two types). The sum then reads a
// particle's type, 4 bytes, and takes the four from this table, one lane permutation of
// a register each on AVX-512, instead of streaming four arrays, 32 bytes per
// particle-step. Same values, so the same bits.
#include <array>
#include <cstddef>

namespace grains {

// Whether the engine hands the force sum a table: on AVX-512 a lookup is one permutation
// of a register. On AVX2 it would be a gather from the table, which ran the packing at rest
// slower than the arrays (one thread, portable-avx2 build on the AVX-512 machine, 3 x 2:
// 31.07 against 29.61 ns per particle-step at 25,600 disks, 35.36 against 34.77 at
// 409,600); there, and on narrower builds, a lookup takes a load per lane.
#if defined(__AVX512F__)
inline constexpr bool kTypeTableHelps = true;
#else
inline constexpr bool kTypeTableHelps = false;
#endif

struct TypeTable {
    static constexpr std::size_t kTypes = 8;  // types 0 .. 7: one 8-lane register each
    using Column = std::array<double, kTypes>;
    alignas(64) Column radius{}, mass{}, invMass{}, invInertia{};
};

}  // namespace grains
