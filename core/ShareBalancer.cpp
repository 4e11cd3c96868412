#include "core/ShareBalancer.hpp"

#include <algorithm>
#include <cmath>
#include <string>

#include "core/Error.hpp"

namespace grains {

ShareBalancer::ShareBalancer(std::size_t threads)
    : weights_(std::max<std::size_t>(1, threads),
               1.0 / static_cast<double>(std::max<std::size_t>(1, threads))),
      speed_(weights_.size(), 0.0),
      samples_(weights_.size(), 0.0),
      busy_(weights_.size()) {}

std::vector<std::size_t> ShareBalancer::split(std::size_t chunks) const {
    return splitBy(weights_, chunks);
}

std::vector<std::size_t> ShareBalancer::splitBy(std::span<const double> weights,
                                                std::size_t chunks) {
    const std::size_t shares = weights.size();
    std::vector<std::size_t> edges(shares + 1, 0);
    edges[shares] = chunks;
    const bool oneEach = chunks >= shares;  // else some shares stay empty
    double cumulative = 0.0;
    for (std::size_t t = 1; t < shares; ++t) {
        cumulative += weights[t - 1];
        const auto wanted =
            static_cast<std::size_t>(std::llround(cumulative * static_cast<double>(chunks)));
        const std::size_t low = edges[t - 1] + (oneEach ? 1 : 0);
        const std::size_t high = oneEach ? chunks - (shares - t) : chunks;
        edges[t] = std::clamp(wanted, low, std::max(low, high));
    }
    return edges;
}

double ShareBalancer::passTime(std::span<const std::size_t> edges) const {
    double slowest = 0.0;
    for (std::size_t t = 0; t < speed_.size(); ++t)
        slowest = std::max(slowest, static_cast<double>(edges[t + 1] - edges[t]) / speed_[t]);
    return slowest;
}

bool ShareBalancer::endPass(std::span<const std::size_t> edges) {
    const std::size_t threads = speed_.size();
    bool measured = true;
    for (std::size_t t = 0; t < threads; ++t) {
        const double seconds = busy_[t].seconds;
        busy_[t].seconds = 0.0;
        const auto chunks = static_cast<double>(edges[t + 1] - edges[t]);
        if (chunks > 0.0 && seconds > 0.0) {
            // The mean of the passes so far, then a moving average: the first pass after a
            // start or a new split (cold caches) weighs no more than any other.
            samples_[t] = std::min(samples_[t] + 1.0, kSmoothing);
            speed_[t] += (chunks / seconds - speed_[t]) / samples_[t];
        }
        measured = measured && speed_[t] > 0.0;
    }
    if (threads == 1 || !measured || ++sinceChange_ < (changed_ ? kHold : kFirstHold)) return false;
    double total = 0.0;
    for (const double s : speed_) total += s;
    std::vector<double> balanced(threads);
    for (std::size_t t = 0; t < threads; ++t) balanced[t] = speed_[t] / total;
    const std::vector<std::size_t> better = splitBy(balanced, edges.back());
    if (passTime(better) > (1.0 - kGain) * passTime(edges)) return false;
    weights_ = balanced;
    sinceChange_ = 0;
    changed_ = true;
    return true;
}

void ShareBalancer::setWeights(std::span<const double> weights) {
    if (weights.size() != weights_.size())
        throw InputError(std::to_string(weights.size()) + " thread shares for " +
                         std::to_string(weights_.size()) + " threads");
    double total = 0.0;
    for (const double w : weights) {
        if (!(w > 0.0) || !std::isfinite(w))
            throw InputError("a thread share must be positive and finite, not " +
                             std::to_string(w));
        total += w;
    }
    for (std::size_t t = 0; t < weights.size(); ++t) weights_[t] = weights[t] / total;
    sinceChange_ = 0;
    changed_ = false;
}

void ShareBalancer::discardPass() {
    for (Busy& b : busy_) b.seconds = 0.0;
}

}  // namespace grains
