#pragma once
// `grains series`: a sample's recorded series as CSV with a header line.
#include <cstdint>
#include <ostream>
#include <string>

namespace grains {

void printSeriesCsv(const std::string& file, std::int64_t sample, std::int64_t point,
                    std::ostream& out);

}  // namespace grains
