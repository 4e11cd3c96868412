#pragma once
// Checkpoints inside a protocol ([run] checkpoint_every). Every protocol keeps its loop
// state between two record steps in a ProtocolState (named numbers and arrays); after a
// record step it offers that state, and the sample writes it with the engine and the
// record once checkpoint_every steps have run since the last checkpoint. A protocol given
// a state to resume from skips its set-up (the engine and the record already hold its
// effects) and goes on with the next record interval, so the run continues bitwise.
#include <cstdint>
#include <functional>
#include <map>
#include <string>
#include <vector>

#include "core/Box.hpp"

namespace grains {

struct PositionSnapshot;
struct ProtocolContext;

struct ProtocolState {
    std::map<std::string, double> numbers;
    std::map<std::string, std::vector<double>> arrays;

    // Readers throw InputError naming a missing entry.
    double number(const std::string& name) const;
    std::int64_t integer(const std::string& name) const;
    const std::vector<double>& array(const std::string& name) const;

    void setBox(const std::string& name, const Box& box);
    Box box(const std::string& name) const;
    void setSnapshot(const std::string& name, const PositionSnapshot& s);
    PositionSnapshot snapshot(const std::string& name) const;
};

// Decides when a checkpoint is due: every `every` steps run (0: never inside a protocol).
// Steps are counted across engine resets (oscillate restarts each level from an earlier
// state), so the interval is work done, not the step counter.
class ProtocolCheckpointer {
  public:
    ProtocolCheckpointer(std::int64_t every, std::function<void(const ProtocolState&)> write)
        : every_(every), write_(std::move(write)) {}
    void startAt(std::int64_t step) { last_ = step, pending_ = 0; }
    void recordStep(std::int64_t step, const std::function<ProtocolState()>& state);

  private:
    std::int64_t every_;
    std::function<void(const ProtocolState&)> write_;
    std::int64_t last_ = 0, pending_ = 0;
};

// Called by the protocols after each record step.
void checkpointIfDue(ProtocolContext& ctx, const std::function<ProtocolState()>& state);

}  // namespace grains
