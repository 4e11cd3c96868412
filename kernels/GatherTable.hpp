#pragma once
// The entries of the force pass's gather table: VerletList builds it, sumForcesAndKick
// reads it (VerletList.hpp describes the layout). An entry is a pair index; the sign bit
// marks the particle as the pair's second member, which subtracts the pair force.
#include <cstddef>
#include <cstdint>

namespace grains::gather_table {

inline constexpr std::size_t kLanes = 8;                  // particles per block
inline constexpr std::int32_t kSecondMember = INT32_MIN;  // the sign bit
inline constexpr std::int32_t kPairIndex = INT32_MAX;     // entry & kPairIndex: the pair

}  // namespace grains::gather_table
