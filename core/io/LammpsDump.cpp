#include "core/io/LammpsDump.hpp"

#include <cerrno>
#include <cstring>
#include <utility>
#include <vector>

#include "core/Error.hpp"

namespace grains {

LammpsDump::LammpsDump(std::string path, bool append) : path_(std::move(path)) {
    file_ = std::fopen(path_.c_str(), append ? "a" : "w");
    if (file_ == nullptr)
        throw RunError(path_ + ": cannot open dump file (" + std::strerror(errno) + ")");
}

LammpsDump::~LammpsDump() {
    if (file_ != nullptr) std::fclose(file_);
}

void LammpsDump::writeFrame(const LammpsDumpFrame& frame) {
    if (file_ == nullptr) throw RunError(path_ + ": dump file is closed");
    const std::size_t n = frame.id.size();
    std::vector<std::size_t> sizes{frame.type.size(), frame.radius.size(), frame.x.size(),
                                   frame.y.size()};
    if (frame.velocities)
        sizes.insert(sizes.end(), {frame.vx.size(), frame.vy.size(), frame.omegaz.size()});
    for (std::size_t size : sizes)
        if (size != n)
            throw RunError(path_ + ": dump frame at step " + std::to_string(frame.timestep) +
                           " has arrays of different lengths");
    std::fprintf(file_, "ITEM: TIMESTEP\n%lld\nITEM: NUMBER OF ATOMS\n%zu\n",
                 static_cast<long long>(frame.timestep), n);
    std::fprintf(file_, "ITEM: BOX BOUNDS pp pp pp\n%.17g %.17g\n%.17g %.17g\n%.17g %.17g\n",
                 frame.xlo, frame.xhi, frame.ylo, frame.yhi, frame.zlo, frame.zhi);
    std::fprintf(file_, frame.velocities ? "ITEM: ATOMS id type radius x y z vx vy vz omegaz\n"
                                         : "ITEM: ATOMS id type radius x y z\n");
    for (std::size_t i = 0; i < n; ++i)
        if (!frame.velocities)
            std::fprintf(file_, "%lld %d %.17g %.17g %.17g 0\n",
                         static_cast<long long>(frame.id[i] + frame.idOffset), frame.type[i],
                         frame.radius[i], frame.x[i], frame.y[i]);
        else
            std::fprintf(file_, "%lld %d %.17g %.17g %.17g 0 %.17g %.17g 0 %.17g\n",
                         static_cast<long long>(frame.id[i] + frame.idOffset), frame.type[i],
                         frame.radius[i], frame.x[i], frame.y[i], frame.vx[i], frame.vy[i],
                         frame.omegaz[i]);
    if (std::ferror(file_) != 0)
        throw RunError(path_ + ": write failed (" + std::strerror(errno) + ")");
}

void LammpsDump::flush() {
    if (file_ != nullptr && std::fflush(file_) != 0)
        throw RunError(path_ + ": write failed (" + std::strerror(errno) + ")");
}

void LammpsDump::close() {
    if (file_ == nullptr) return;
    bool failed = std::ferror(file_) != 0;
    if (std::fclose(std::exchange(file_, nullptr)) != 0 || failed)
        throw RunError(path_ + ": write failed (" + std::strerror(errno) + ")");
}

}  // namespace grains
