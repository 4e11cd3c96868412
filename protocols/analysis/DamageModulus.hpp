#pragma once
// Shear modulus under small stress oscillations at several pre-failure levels, and the
// damage index D = 1 - G / G_0 (main text, "Damage accumulation vs. mechanical healing";
// Supplementary Sec. "Damage-based Analysis").
//
// G of a loop: half the slope of the least-squares line of sigma against eps over the last
// full cycle (d sigma = 2 G d eps, the paper's slope 2G). For an elliptical loop, strain
// lagging by phi, this slope is the storage part (d sigma / d eps) cos phi: the dissipative
// part of the response averages out rather than tilting the estimate, and every sample of
// the cycle is used, not only its turning points.
//
// Creep: a loaded packing may still flow during the cycle (frictionless samples at a fair
// fraction of sigma_f do), and a strain drift of the order of the oscillation amplitude
// tilts that regression towards zero. With removeDrift, each signal over the window is
// fitted by a + b k + c sin(2 pi k / n) + d cos(2 pi k / n) (k the sample index, the window
// taken as one period of n samples) and only a + b k is subtracted before the regression:
// a linear drift goes, the loop (harmonic at the drive frequency) stays, and for a drift-free
// loop the result is the same.
//
// G_0 (the sigma -> 0 limit): per sample, the intercept at sigma = 0 of the straight line
// fitted to G(sigma) over the g0Levels lowest levels (default 3; 1 takes the lowest level
// itself). Extrapolation because even the lowest level is already loaded; only a few
// levels because G(sigma) bends down near failure.
//
// Ensemble: per level (levels matched by index across samples) the mean and standard error
// (sd / sqrt(n)) of sigma, Delta = 1 - sigma / sigma_f, G and D, each D computed within its
// own sample with its own G_0 so sample-to-sample stiffness scatter cancels.
#include <cstddef>
#include <limits>
#include <span>
#include <vector>

namespace grains {

struct OscillationRecord {
    double level = std::numeric_limits<double>::quiet_NaN();  // NaN: mean stress of the loop
    std::span<const double> stress;
    std::span<const double> strain;
};

struct LoopModulus {
    double level = 0.0;
    double modulus = 0.0;        // G
    double modulusStdErr = 0.0;  // from the line fit (samples along a loop are not independent)
    double rSquared = 0.0;
    std::size_t samples = 0;  // samples in the loop used
};

struct DamageModulusOptions {
    std::size_t samplesPerCycle =
        0;  // > 0: use the last samplesPerCycle samples; 0: the whole record
    std::size_t g0Levels = 3;
    bool removeDrift = false;  // subtract a linear strain (and stress) drift over the window
};

// Standard errors are NaN with fewer than two samples.
struct DamageLevel {
    double sigma = 0.0, sigmaStdErr = 0.0;
    double delta = 0.0, deltaStdErr = 0.0;
    double modulus = 0.0, modulusStdErr = 0.0;
    double damage = 0.0, damageStdErr = 0.0;
    std::size_t samples = 0;
};

struct DamageCurve {
    double g0 = 0.0, g0StdErr = 0.0;
    std::vector<DamageLevel> levels;
    std::size_t samples = 0;
};

// Throws InputError on mismatched lengths, fewer than 3 samples in the loop or no strain
// variation.
LoopModulus loopModulus(const OscillationRecord& record, std::size_t samplesPerCycle = 0,
                        bool removeDrift = false);

class DamageModulus {
  public:
    explicit DamageModulus(DamageModulusOptions options = {});

    // One sample's levels (any order; sorted by level) and its failure stress. Every sample
    // must have the same number of levels. Returns the per-level moduli, sorted.
    std::vector<LoopModulus> addSample(std::span<const OscillationRecord> levels, double sigmaF);
    DamageCurve curve() const;
    std::size_t count() const { return g0_.size(); }

    // G_0 of one sample from its level-sorted moduli (see header comment).
    static double intactModulus(std::span<const LoopModulus> sorted, std::size_t g0Levels);

  private:
    DamageModulusOptions options_;
    std::vector<std::vector<LoopModulus>> moduli_;
    std::vector<double> g0_, sigmaF_;
};

}  // namespace grains
