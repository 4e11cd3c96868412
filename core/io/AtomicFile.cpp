#include "core/io/AtomicFile.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <string>
#include <utility>

#include "core/Error.hpp"

namespace grains {

namespace {

std::string errnoText() {
    return std::strerror(errno);
}

// Opens `path` with `flags` and fsyncs it; EINVAL on a folder means the file system cannot
// sync folders (some network mounts), which is not worth failing a run for.
void syncPath(const std::string& path, int flags, bool isFolder) {
    int fd = ::open(path.c_str(), flags | O_CLOEXEC);
    if (fd < 0) throw RunError(path + ": cannot open to sync (" + errnoText() + ")");
    if (::fsync(fd) != 0 && !(isFolder && (errno == EINVAL || errno == EROFS))) {
        std::string why = errnoText();
        ::close(fd);
        throw RunError(path + ": fsync failed (" + why + ")");
    }
    ::close(fd);
}

}  // namespace

std::string temporaryPathFor(const std::string& finalPath) {
    return finalPath + ".tmp-" + std::to_string(static_cast<long long>(::getpid()));
}

void commitTemporary(const std::string& tmp, const std::string& finalPath) {
    syncPath(tmp, O_RDONLY, false);
    if (std::rename(tmp.c_str(), finalPath.c_str()) != 0)
        throw RunError(finalPath + ": cannot rename " + tmp + " over it (" + errnoText() + ")");
    std::filesystem::path folder = std::filesystem::path(finalPath).parent_path();
    syncPath(folder.empty() ? std::string(".") : folder.string(), O_RDONLY | O_DIRECTORY, true);
}

void discardTemporary(const std::string& tmp) noexcept {
    std::error_code ignored;
    std::filesystem::remove(tmp, ignored);
}

AtomicFile::AtomicFile(std::string finalPath)
    : final_(std::move(finalPath)), tmp_(temporaryPathFor(final_)) {}

AtomicFile::~AtomicFile() {
    if (!committed_) discardTemporary(tmp_);
}

void AtomicFile::commit() {
    commitTemporary(tmp_, final_);
    committed_ = true;
}

}  // namespace grains
