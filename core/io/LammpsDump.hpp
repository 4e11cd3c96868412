#pragma once
// LAMMPS text dump (`dump custom` layout) for OVITO and LAMMPS's `read_dump`:
//   ITEM: TIMESTEP / ITEM: NUMBER OF ATOMS / ITEM: BOX BOUNDS pp pp pp /
//   ITEM: ATOMS id type radius x y z vx vy vz omegaz
// Frames are appended one after another to one file, as `dump` does; z and vz are 0 (2D).
#include <cstdint>
#include <cstdio>
#include <span>
#include <string>

namespace grains {

// One frame, as views of the caller's arrays (all of one length, in any particle order).
struct LammpsDumpFrame {
    std::int64_t timestep = 0;
    double xlo = 0.0, xhi = 0.0, ylo = 0.0, yhi = 0.0, zlo = -0.5, zhi = 0.5;
    std::span<const std::int32_t> id;  // written as id + idOffset: LAMMPS ids start at 1
    std::int64_t idOffset = 0;
    std::span<const std::int32_t> type;
    std::span<const double> radius, x, y, vx, vy, omegaz;
    // false: a frame of positions only (`id type radius x y z`); vx, vy, omegaz are ignored.
    bool velocities = true;
};

class LammpsDump {
  public:
    // Truncates `path` unless `append`; RunError if it cannot be opened.
    explicit LammpsDump(std::string path, bool append = false);
    ~LammpsDump();
    LammpsDump(const LammpsDump&) = delete;
    LammpsDump& operator=(const LammpsDump&) = delete;

    // Numbers use %.17g so a frame restarts a run exactly. RunError on a write failure or
    // arrays of different lengths.
    void writeFrame(const LammpsDumpFrame& frame);
    void flush();
    void close();  // idempotent; RunError if the final write-out fails

    const std::string& path() const { return path_; }

  private:
    std::string path_;
    std::FILE* file_ = nullptr;
};

}  // namespace grains
