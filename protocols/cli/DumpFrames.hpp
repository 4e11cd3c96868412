#pragma once
// The particle frames a result file holds for one sample, in step order: the start and
// the end of every stored stress drop (positions only: drops are kept for the strain-field
// analysis, and velocities would more than double their size), then the final state
// (positions, velocities, spins). Every frame gets the per-particle contact count,
// recomputed from positions and radii with the engine's criterion (overlap > 0 under the
// minimum image), so it need not be stored.
#include <cstdint>
#include <string>
#include <vector>

namespace grains {

struct FrameInfo {
    std::string label;  // "drop 3 start", "drop 3 end", "final"
    std::int64_t step = 0;
    bool hasVelocities = false;
};

struct ParticleFrame {
    FrameInfo info;
    double lx = 0, ly = 0;
    // Original particle order; positions wrapped into [0, lx) x [0, ly).
    std::vector<double> x, y, radius;
    std::vector<std::int32_t> type;
    std::vector<double> vx, vy, omega;  // empty unless info.hasVelocities
    std::vector<std::int32_t> contacts;
};

// The frames of sample `sample` (at sweep point `point`, -1 for none) of a result file.
// InputError naming the file when it is not a result file or has no such sample.
std::vector<FrameInfo> listFrames(const std::string& file, std::int64_t point, std::int64_t sample);

// Frame `frame` of that list; a negative index counts from the end (-1: the final state).
ParticleFrame readFrame(const std::string& file, std::int64_t point, std::int64_t sample,
                        std::int64_t frame);

// Contacts per particle: pairs with |r_i - r_j| < R_i + R_j, minimum image in the box.
// InputError when the arrays differ in length.
std::vector<std::int32_t> contactCounts(const std::vector<double>& x, const std::vector<double>& y,
                                        const std::vector<double>& radius, double lx, double ly);

}  // namespace grains
