#include "protocols/SampleRecord.hpp"

#include <stdexcept>

namespace grains {

void SeriesTable::append(const std::vector<std::pair<const char*, double>>& row) {
    if (rows_ > 0 && row.size() != columns_.size())
        throw std::logic_error("series row with a different set of columns");
    for (const auto& [name, value] : row) {
        auto& col = columns_[name];
        if (col.size() != rows_)
            throw std::logic_error(std::string("series column out of step: ") + name);
        col.push_back(value);
    }
    ++rows_;
}

}  // namespace grains
