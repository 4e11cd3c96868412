#pragma once
// Unwrapped particle positions in the original order, as the analysis needs them.
#include <cstdint>
#include <vector>

#include "core/Engine.hpp"

namespace grains {

struct PositionSnapshot {
    std::int64_t step = 0;
    double lx = 0, ly = 0;
    std::vector<double> x, y;
};

PositionSnapshot capturePositions(const Engine& engine);

}  // namespace grains
