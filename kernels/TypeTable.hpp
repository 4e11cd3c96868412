#pragma once
// The constants of each particle type, for the force sum. In the paper's scenes a type
// fixes a disk's radius, mass, 1/m and 1/I (bidisperse: two types). The sum then reads a
// particle's type, 4 bytes, and takes the four from this table, one lane permutation of
// a register each on AVX-512, instead of streaming four arrays, 32 bytes per
// particle-step. Same values, so the same bits.
#include <array>
#include <cstddef>

namespace grains {

struct TypeTable {
    static constexpr std::size_t kTypes = 8;  // types 0 .. 7: one 8-lane register each
    using Column = std::array<double, kTypes>;
    alignas(64) Column radius{}, mass{}, invMass{}, invInertia{};
};

}  // namespace grains
