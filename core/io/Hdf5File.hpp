#pragma once
// RAII wrapper over the HDF5 C API for the few things grains stores: nested groups, 1-D
// arrays of double / int64 / uint8, 2-D double matrices and scalar attributes.
//
// Every failed HDF5 call becomes an exception naming the file and object: InputError when
// the file is not what we expect (missing, not HDF5, wrong object type or shape), RunError
// when writing fails (full disk, permissions). HDF5's own error printing is switched off.
//
// Thread safety: Debian's libhdf5 may be built without its global lock, so every member
// (constructors and destructor included) holds one process-wide mutex. Threads may share
// or own files freely; calls are serialised, which is fine for output-bound traffic.
#include <cstddef>
#include <cstdint>
#include <mutex>
#include <span>
#include <string>
#include <vector>

namespace grains {

// Row-major rows x cols block of doubles, as stored in a 2-D dataset.
struct Hdf5Matrix {
    std::size_t rows = 0;
    std::size_t cols = 0;
    std::vector<double> values;  // values[r * cols + c]
};

class Hdf5File {
  public:
    enum class Mode {
        Create,          // new file; InputError if it exists
        CreateTruncate,  // new file, replacing any existing one
        ReadOnly,
        ReadWrite,
    };

    Hdf5File(std::string path, Mode mode);
    ~Hdf5File();  // closes without throwing; call close() to see late write errors
    Hdf5File(Hdf5File&& other) noexcept;
    Hdf5File& operator=(Hdf5File&& other) noexcept;
    Hdf5File(const Hdf5File&) = delete;
    Hdf5File& operator=(const Hdf5File&) = delete;

    const std::string& path() const { return path_; }
    bool isOpen() const { return id_ >= 0; }

    // Paths are absolute ("/samples/3/series"); a missing leading '/' is tolerated.
    void createGroups(const std::string& groupPath);  // like mkdir -p
    bool exists(const std::string& objectPath) const;
    bool isGroup(const std::string& objectPath) const;
    // Names of the links in a group, in HDF5's name order (byte-wise: "10" sorts before "9").
    std::vector<std::string> children(const std::string& groupPath) const;

    // Writers create missing parent groups. An existing dataset of the same type and shape
    // is overwritten in place; one of another type or shape is replaced.
    void writeDoubleArray(const std::string& datasetPath, std::span<const double> values);
    void writeInt64Array(const std::string& datasetPath, std::span<const std::int64_t> values);
    void writeUint8Array(const std::string& datasetPath, std::span<const std::uint8_t> values);
    // `rowMajor` holds rows*cols values.
    void writeDoubleMatrix(const std::string& datasetPath, std::span<const double> rowMajor,
                           std::size_t rows, std::size_t cols);

    std::vector<double> readDoubleArray(const std::string& datasetPath) const;
    std::vector<std::int64_t> readInt64Array(const std::string& datasetPath) const;
    std::vector<std::uint8_t> readUint8Array(const std::string& datasetPath) const;
    Hdf5Matrix readDoubleMatrix(const std::string& datasetPath) const;

    // Scalar attributes on any object (group or dataset, "/" for the file); writing replaces
    // an existing attribute of that name. Strings are stored as variable-length UTF-8 (h5py
    // reads them as str); fixed-length strings are accepted on reading.
    void writeStringAttribute(const std::string& objectPath, const std::string& name,
                              const std::string& value);
    void writeDoubleAttribute(const std::string& objectPath, const std::string& name, double value);
    void writeInt64Attribute(const std::string& objectPath, const std::string& name,
                             std::int64_t value);
    bool hasAttribute(const std::string& objectPath, const std::string& name) const;
    std::string readStringAttribute(const std::string& objectPath, const std::string& name) const;
    double readDoubleAttribute(const std::string& objectPath, const std::string& name) const;
    std::int64_t readInt64Attribute(const std::string& objectPath, const std::string& name) const;

    // Names of the attributes on an object, in name order.
    std::vector<std::string> attributeNames(const std::string& objectPath) const;

    // Copies the object (group with everything below it, or dataset) at sourcePath of
    // `source` to destPath here; the parent group of destPath must exist.
    void copyFrom(const Hdf5File& source, const std::string& sourcePath,
                  const std::string& destPath);

    void flush();  // pushes HDF5's buffers to the OS (not an fsync)
    void close();  // idempotent; throws RunError if the final write-out fails

    // Arrays longer than this are stored chunked and deflated; see Hdf5File.cpp.
    static constexpr std::size_t kCompressAbove = 4096;

    // The lock every member takes; hold it around any direct HDF5 call made elsewhere.
    static std::recursive_mutex& libraryMutex();

  private:
    void requireOpen() const;
    void requireWritable(const std::string& objectPath) const;
    std::string where(const std::string& objectPath) const;  // "FILE: /object"

    std::string path_;
    std::int64_t id_ = -1;  // the hid_t, kept as its underlying type so <hdf5.h> stays private
    bool writable_ = false;
};

}  // namespace grains
