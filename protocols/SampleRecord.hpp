#pragma once
// Everything one sample produces, held in memory until the sample is written: the
// recorded series, each protocol's results, the drop snapshots and the final state.
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace grains {

// One row of named columns per record step; every column has one value per row.
class SeriesTable {
  public:
    void append(const std::vector<std::pair<const char*, double>>& row);
    const std::map<std::string, std::vector<double>>& columns() const { return columns_; }
    std::size_t rows() const { return rows_; }

  private:
    std::map<std::string, std::vector<double>> columns_;
    std::size_t rows_ = 0;
};

struct ProtocolResult {
    std::string kind;
    std::map<std::string, double> values;               // e.g. sigma_f, eps_f, converged, steps
    std::map<std::string, std::vector<double>> arrays;  // e.g. levels, G per level
};

// Particle positions (unwrapped, original order) at the start and end of a stress drop.
struct DropSnapshot {
    double sigmaStart = 0, sigmaEnd = 0, epsStart = 0, epsEnd = 0;
    double lxStart = 0, lyStart = 0, lxEnd = 0, lyEnd = 0;
    std::int64_t stepStart = 0, stepEnd = 0;
    std::vector<double> xStart, yStart, xEnd, yEnd;
};

struct FinalState {
    double lx = 0, ly = 0;
    std::vector<double> x, y, vx, vy, omega, radius;  // original order, x,y unwrapped
    std::vector<std::int64_t> type;
};

struct SampleRecord {
    std::int64_t index = 0;
    std::uint64_t seed = 0;
    std::string effects;
    double wallSeconds = 0;
    std::int64_t steps = 0;
    SeriesTable series;
    std::vector<ProtocolResult> protocols;
    std::vector<DropSnapshot> drops;
    FinalState final;
};

}  // namespace grains
