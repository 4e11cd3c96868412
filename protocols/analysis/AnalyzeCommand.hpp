#pragma once
// `grains analyze FILE.h5`: runs the measurement library over every sample (and every
// sweep point) of a result file and writes the results back into the same file under
// /analysis (docs/analysis.md, "Analysis in the result file").
//
// Per point (/analysis/points/<p>, p = 0 for a file without a sweep):
//   load        strain-controlled load curves: sigma_f, eps_f, eps_v at the peak, steady
//               state and post-peak drop, with standard errors (LoadCurveStatistics), and
//               sigma_f, eps_f of the stress-controlled runs;
//   strain      local shear strain of each post-peak drop (eps_start > eps_f of its sample,
//               as the paper), per-drop statistics and the maps of a typical and of the
//               largest drop (StrainField);
//   correlation C_eps map, radial cuts, angular profile, power-law exponents nu with
//               bootstrap and jackknife errors, two-Gaussian theta_peak, -cos 4theta
//               amplitude and the Mohr-Coulomb comparison (StrainCorrelation, MohrCoulomb);
//   avalanches  catalogue from the biaxial_stress series against the imposed stress,
//               <S> and S_max per Delta bin, exponential and power-law S_max fits;
//   damage      G per oscillation level (the last cycle of each level), G_0 and
//               D = 1 - G/G_0 with standard errors (DamageModulus).
//
// The run file is never modified in place: the analysis is computed first, then the file
// is rewritten into a temporary next to it (everything but /analysis copied, the new
// /analysis written, parts of an earlier /analysis that were not recomputed kept) and
// renamed over it, so a failed analysis leaves the run file as it was.
#include <cstddef>
#include <cstdint>
#include <iosfwd>
#include <string>
#include <vector>

namespace grains {

struct AnalyzeOptions {
    std::string file;
    // "load", "strain", "correlation", "avalanches", "damage" or "all"; empty means "all".
    // With "all" a measurement whose data the file lacks is skipped (and said so); one
    // named explicitly that has no data is an InputError.
    std::vector<std::string> what;

    // Strain fields and correlations.
    double width = 2.0;  // Gaussian coarse-graining width w (small diameters)
    double rMin = 0.0;   // fit and angular range; 0: 2 w
    double rMax = 0.0;   // 0: min(Lx, Ly) / 4
    std::vector<double> cutAngles = {0.0, 45.0, 60.0, 90.0, 120.0, 135.0};  // radial cuts (deg)
    int angles = 180;       // angular profile resolution on [0, 180)
    int fitPoints = 20;     // log-spaced radii per power-law fit
    int bootstrap = 400;    // resamples for the nu error bars
    bool allDrops = false;  // also pre-peak drops (the paper uses post-peak only)
    // A drop is "post-peak" when it starts after the stress first reached yieldFraction
    // sigma_f of its sample; 1 means after the (smoothed) peak itself. Below 1 for a load
    // curve without overshoot (mu = 0), whose maximum falls late and at random on the plateau.
    double yieldFraction = 1.0;

    // Avalanches.
    double madFactor = 5.0;     // noise floor median + k * 1.4826 MAD
    int deltaBins = 16;         // log bins of Delta for <S>, S_max and the fits
    double deltaLow = 0.0;      // lowest bin edge; 0: max(1e-3, 10 ramp steps / sigma_f)
    double fitDeltaMin = 0.01;  // S_max fits over bins with midpoint in [min, max]
    double fitDeltaMax = 1.0;

    // Damage.
    std::size_t g0Levels = 3;  // levels in the G_0 extrapolation

    bool write = true;  // write /analysis back into the file
    bool csv = false;   // print a CSV table instead of the summary
    // The table with csv: "load", "drops", "angular", "radial", "fits", "avalanches",
    // "bins", "damage"; empty: from the first of `what` (load -> load, strain -> drops,
    // correlation -> angular, avalanches -> bins, damage -> damage, all -> load).
    std::string csvWhat;
};

// Throws InputError for a missing or foreign file, unknown `what` or csvWhat, or missing
// data (e.g. "no drops recorded: run biaxial_strain with drop_threshold > 0"); RunError
// when the file cannot be rewritten. `out` receives the summary or the CSV table.
void analyzeFile(const AnalyzeOptions& options, std::ostream& out);

}  // namespace grains
