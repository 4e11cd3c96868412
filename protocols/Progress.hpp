#pragma once
// Progress of an ensemble: a bar with samples done, throughput and ETA on a terminal,
// plain lines otherwise (logs, CI). Thread-safe.
#include <chrono>
#include <cstdint>
#include <mutex>
#include <string>

namespace grains {

class Progress {
  public:
    Progress(std::int64_t total, std::int64_t alreadyDone, bool enabled);
    void sampleFinished(std::int64_t index, double wallSeconds);
    void note(const std::string& line);
    void finish();

  private:
    void draw(bool final);
    std::mutex mutex_;
    std::int64_t total_, done_, doneAtStart_;
    bool enabled_, terminal_;
    std::chrono::steady_clock::time_point start_;
};

}  // namespace grains
