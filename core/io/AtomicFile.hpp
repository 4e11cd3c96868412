#pragma once
// Write-then-rename, so that a run that fails half-way never clobbers an existing output:
// everything is written to a temporary in the same folder (rename is atomic only within one
// file system) and renamed over the final name only once it is complete and on disk.
#include <string>

namespace grains {

// `finalPath` + ".tmp-<pid>": unique per process, and recognisable as debris after a crash.
std::string temporaryPathFor(const std::string& finalPath);

// fsync `tmp`, rename it to `finalPath` (replacing any old file), then fsync the folder so
// the rename itself survives a power cut. Throws RunError naming the file on failure.
void commitTemporary(const std::string& tmp, const std::string& finalPath);

// Removes `tmp` if it exists. Never throws: it runs on error paths and in destructors.
void discardTemporary(const std::string& tmp) noexcept;

// Scope guard for the above: the temporary is discarded unless commit() was called.
class AtomicFile {
  public:
    explicit AtomicFile(std::string finalPath);
    ~AtomicFile();
    AtomicFile(const AtomicFile&) = delete;
    AtomicFile& operator=(const AtomicFile&) = delete;

    const std::string& temporaryPath() const { return tmp_; }
    const std::string& finalPath() const { return final_; }
    void commit();  // the caller must have closed its handle on temporaryPath() first

  private:
    std::string final_;
    std::string tmp_;
    bool committed_ = false;
};

}  // namespace grains
