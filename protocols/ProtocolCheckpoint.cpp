#include "protocols/ProtocolCheckpoint.hpp"

#include <algorithm>

#include "core/Error.hpp"
#include "protocols/ProtocolContext.hpp"
#include "protocols/Snapshot.hpp"

namespace grains {

double ProtocolState::number(const std::string& name) const {
    const auto it = numbers.find(name);
    if (it == numbers.end()) throw InputError("protocol checkpoint: no number " + name);
    return it->second;
}

std::int64_t ProtocolState::integer(const std::string& name) const {
    return static_cast<std::int64_t>(number(name));
}

const std::vector<double>& ProtocolState::array(const std::string& name) const {
    const auto it = arrays.find(name);
    if (it == arrays.end()) throw InputError("protocol checkpoint: no array " + name);
    return it->second;
}

void ProtocolState::setBox(const std::string& name, const Box& b) {
    numbers[name + "_lx"] = b.lx;
    numbers[name + "_ly"] = b.ly;
}

Box ProtocolState::box(const std::string& name) const {
    return Box{number(name + "_lx"), number(name + "_ly")};
}

void ProtocolState::setSnapshot(const std::string& name, const PositionSnapshot& s) {
    numbers[name + "_step"] = static_cast<double>(s.step);
    numbers[name + "_lx"] = s.lx;
    numbers[name + "_ly"] = s.ly;
    arrays[name + "_x"] = s.x;
    arrays[name + "_y"] = s.y;
}

PositionSnapshot ProtocolState::snapshot(const std::string& name) const {
    return {integer(name + "_step"), number(name + "_lx"), number(name + "_ly"), array(name + "_x"),
            array(name + "_y")};
}

void ProtocolCheckpointer::recordStep(std::int64_t step,
                                      const std::function<ProtocolState()>& state) {
    pending_ += std::max<std::int64_t>(0, step - last_);
    last_ = step;
    if (every_ <= 0 || pending_ < every_) return;
    write_(state());
    pending_ = 0;
}

void checkpointIfDue(ProtocolContext& ctx, const std::function<ProtocolState()>& state) {
    if (ctx.checkpointer) ctx.checkpointer->recordStep(ctx.engine.stepCount(), state);
}

}  // namespace grains
