#include "core/PackingGenerator.hpp"

#include <cmath>
#include <numbers>

#include "core/Rng.hpp"

namespace grains {

Box generateRandomPacking(const RandomPacking& spec, ParticleStore& p) {
    const auto n = static_cast<std::size_t>(spec.n);
    const auto nBig =
        static_cast<std::size_t>(std::llround(spec.bigFraction * static_cast<double>(spec.n)));
    const double rb = spec.smallRadius * spec.sizeRatio;
    p.resize(n);
    double diskArea = 0.0;
    for (std::size_t i = 0; i < n; ++i) {
        const bool big = i >= n - nBig;
        p.radius[i] = big ? rb : spec.smallRadius;
        p.type[i] = big ? 2 : 1;
        diskArea += std::numbers::pi * p.radius[i] * p.radius[i];
    }
    const double side = std::sqrt(diskArea / spec.packingFraction);
    Box box{side, side};
    Rng rng(spec.seed);
    for (std::size_t i = 0; i < n; ++i) {
        p.x[i] = rng.uniform() * side;
        p.y[i] = rng.uniform() * side;
    }
    return box;
}

}  // namespace grains
