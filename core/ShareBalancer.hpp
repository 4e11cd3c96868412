#pragma once
// How the force chunks are split over an engine's threads: in proportion to how fast each
// thread has been running them. The vCPUs of a virtual machine need not run at the same
// speed: on this project's machine one ran the step ~1.4x slower than the other for
// minutes at a time (a 512-bit FMA loop, though, ran as fast on both, alone or together),
// and an even split then waits on the slower one at every step.
//
// A split decides only which thread computes what: the force pass and the drift give the
// same bits under any split (ForcePassSchedule.hpp).
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

#include "core/AlignedVector.hpp"

namespace grains {

class ShareBalancer {
  public:
    explicit ShareBalancer(std::size_t threads = 1);

    // The split's fractions, one per thread, summing to 1 (up to rounding).
    std::span<const double> weights() const { return weights_; }

    // One edge more than threads: thread t's share is chunks [edges[t], edges[t + 1]), at least
    // one each while there are as many chunks as threads.
    std::vector<std::size_t> split(std::size_t chunks) const;

    // Fixes the split's fractions (positive, one per thread; normalised here) until the
    // speeds call for another: for tests and experiments.
    void setWeights(std::span<const double> weights);

    // Thread t adds its busy time in the current pass (thread t only: one cache line each).
    void addBusy(std::size_t t, double seconds) { busy_[t].seconds += seconds; }

    // Serially, after a pass run with `edges`: folds each thread's speed in (chunks per
    // busy second, smoothed over ~kSmoothing passes). True when the split of the current
    // speeds would be at least kGain faster than `edges` and the last change is kHold or
    // more passes back (kFirstHold before the first): the caller then plans its pass
    // again with split().
    bool endPass(std::span<const std::size_t> edges);
    // Forgets the busy times of a pass that is not to count (one outside the stepping).
    void discardPass();

    static constexpr double kSmoothing = 16.0;
    static constexpr double kGain = 0.03;
    // A new split costs the gather table's rebuild (~25 ns per particle on one thread,
    // about two steps), so changes come seldom: at most 2 / kHold of the time.
    static constexpr std::int64_t kHold = 128;
    // The first change comes sooner: a short run (the relax scene's 200 steps of
    // bench/scaling) would otherwise spend most of its steps on the even split.
    static constexpr std::int64_t kFirstHold = 16;

  private:
    static std::vector<std::size_t> splitBy(std::span<const double> weights, std::size_t chunks);
    // The slowest thread's time for a pass split by `edges`, at the current speeds.
    double passTime(std::span<const std::size_t> edges) const;

    struct alignas(kCacheLine) Busy {
        double seconds = 0.0;
    };
    std::vector<double> weights_;  // fractions of the chunks, summing to 1
    std::vector<double> speed_;    // chunks per busy second; 0 until measured
    std::vector<double> samples_;  // passes in speed_, up to kSmoothing
    std::vector<Busy, AlignedAllocator<Busy>> busy_;
    std::int64_t sinceChange_ = 0;
    bool changed_ = false;  // since construction or setWeights
};

}  // namespace grains
