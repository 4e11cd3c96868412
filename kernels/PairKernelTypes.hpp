#pragma once
// What the pair-force kernels read and write: spans of exactly the fields they touch.
// Kernels never see the scene, the store or the list containers.
#include <cstddef>
#include <cstdint>

namespace grains {

struct ContactParams {
    double kn = 1.0, kt = 0.5, mu = 0.4, gammaN = 0.0, gammaT = 0.0, dt = 0.05;
};

struct PairInputs {
    const std::int32_t* pairI;
    const std::int32_t* pairJ;
    std::size_t count;
    const double *x, *y, *vx, *vy, *omega, *radius, *mass;
    double lx, ly;
    // Length of the particle arrays. The SIMD kernel loads the first members of a block of
    // pairs as one contiguous window when they are close (the list is sorted by first
    // member), which needs the window in range; 0 leaves it to gathers.
    std::size_t particles = 0;
};

struct PairOutputs {
    // Pair k's force record (ForceRecord.hpp) at force + 4 (k - forceBase), its history at
    // history0[k]: the engine keeps the forces of each block of pairs only while they are
    // needed, in a few reused slots (ForcePassSchedule). The record holds the force on i
    // from j (j gets minus it) and tq = e_n x F_t: torque_i -= R_i tq, torque_j -= R_j tq.
    double* force;
    double* history0;  // scalar along e_t, or x of the vector
    double* history1;  // y of the vector (projected history only)
    std::size_t forceBase = 0;
};

// Partial sums over one fixed block of pairs. Blocks are summed in order afterwards, so
// a reduction is bitwise the same for any thread count.
struct PairBlockSums {
    double wxx = 0, wyy = 0, wxy = 0;  // sum of d_a F_b (pair virial, compression positive)
    double overlap = 0;                // sum of overlaps of touching pairs
    double contacts = 0, sliding = 0;  // counts (exact in double up to 2^53)
    PairBlockSums& operator+=(const PairBlockSums& o) {
        wxx += o.wxx;
        wyy += o.wyy;
        wxy += o.wxy;
        overlap += o.overlap;
        contacts += o.contacts;
        sliding += o.sliding;
        return *this;
    }
};

// A multiple of every SIMD width, and small enough that two threads get equal shares of
// a 6,400-disk list (17,500 pairs: 2,048-pair blocks split it 5:4).
inline constexpr std::size_t kPairBlock = 512;

}  // namespace grains
