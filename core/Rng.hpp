#pragma once
// Counter-free, platform-independent random numbers: splitmix64 to derive seeds and
// xoshiro256** to draw. The standard library's distributions differ between library
// versions, so uniform doubles are built from the raw bits here.
#include <cstdint>

namespace grains {

inline std::uint64_t splitMix64(std::uint64_t& state) {
    std::uint64_t z = (state += 0x9e3779b97f4a7c15ULL);
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
    return z ^ (z >> 31);
}

// The seed of sample k of a scene: independent streams for every (sceneSeed, k).
inline std::uint64_t deriveSeed(std::uint64_t sceneSeed, std::uint64_t k) {
    std::uint64_t s = sceneSeed * 0x100000001b3ULL + 0x51ed270b27ULL;
    s ^= splitMix64(s) + k;
    return splitMix64(s);
}

class Rng {
  public:
    explicit Rng(std::uint64_t seed) {
        for (auto& w : s_) w = splitMix64(seed);
    }
    std::uint64_t next() {
        const std::uint64_t result = rotl(s_[1] * 5, 7) * 9;
        const std::uint64_t t = s_[1] << 17;
        s_[2] ^= s_[0];
        s_[3] ^= s_[1];
        s_[1] ^= s_[2];
        s_[0] ^= s_[3];
        s_[2] ^= t;
        s_[3] = rotl(s_[3], 45);
        return result;
    }
    // Uniform in [0, 1) with 53 random bits.
    double uniform() { return static_cast<double>(next() >> 11) * 0x1.0p-53; }

  private:
    static std::uint64_t rotl(std::uint64_t x, int k) { return (x << k) | (x >> (64 - k)); }
    std::uint64_t s_[4];
};

}  // namespace grains
