#include "protocols/Progress.hpp"

#include <unistd.h>

#include <cstdio>

namespace grains {

namespace {
std::string formatDuration(double seconds) {
    char buf[32];
    const auto s = static_cast<long long>(seconds + 0.5);
    if (s >= 3600)
        std::snprintf(buf, sizeof buf, "%lldh%02lldm", s / 3600, (s % 3600) / 60);
    else
        std::snprintf(buf, sizeof buf, "%lldm%02llds", s / 60, s % 60);
    return buf;
}
}  // namespace

Progress::Progress(std::int64_t total, std::int64_t alreadyDone, bool enabled)
    : total_(total),
      done_(alreadyDone),
      doneAtStart_(alreadyDone),
      enabled_(enabled),
      terminal_(::isatty(STDERR_FILENO) != 0),
      start_(std::chrono::steady_clock::now()) {
    std::lock_guard lock(mutex_);
    if (enabled_ && terminal_) draw(false);
}

void Progress::sampleFinished(std::int64_t index, double wallSeconds) {
    std::lock_guard lock(mutex_);
    ++done_;
    if (!enabled_) return;
    if (terminal_) {
        draw(false);
    } else {
        const double elapsed =
            std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
        const double rate = static_cast<double>(done_ - doneAtStart_) / elapsed;
        std::fprintf(stderr,
                     "grains: sample %lld done in %.1f s (%lld/%lld, %.3g samples/h, ETA %s)\n",
                     static_cast<long long>(index), wallSeconds, static_cast<long long>(done_),
                     static_cast<long long>(total_), rate * 3600.0,
                     formatDuration(static_cast<double>(total_ - done_) / rate).c_str());
    }
}

void Progress::note(const std::string& line) {
    std::lock_guard lock(mutex_);
    if (terminal_ && enabled_) std::fprintf(stderr, "\r\033[K");
    std::fprintf(stderr, "%s\n", line.c_str());
    if (terminal_ && enabled_) draw(false);
}

void Progress::finish() {
    std::lock_guard lock(mutex_);
    if (enabled_ && terminal_) draw(true);
}

void Progress::draw(bool final) {
    const double elapsed =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
    const std::int64_t fresh = done_ - doneAtStart_;
    const double rate = elapsed > 0 ? static_cast<double>(fresh) / elapsed : 0.0;
    constexpr int width = 30;
    const int filled = total_ > 0 ? static_cast<int>(width * done_ / total_) : width;
    std::string bar(static_cast<std::size_t>(filled), '#');
    bar.resize(width, '.');
    const std::string eta =
        fresh > 0 ? formatDuration(static_cast<double>(total_ - done_) / rate) : "--";
    std::fprintf(stderr, "\r\033[K[%s] %lld/%lld samples  %.3g samples/h  elapsed %s  ETA %s%s",
                 bar.c_str(), static_cast<long long>(done_), static_cast<long long>(total_),
                 rate * 3600.0, formatDuration(elapsed).c_str(), eta.c_str(), final ? "\n" : "");
    std::fflush(stderr);
}

}  // namespace grains
