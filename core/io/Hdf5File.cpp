#include "core/io/Hdf5File.hpp"

#include <hdf5.h>

#include <algorithm>
#include <filesystem>
#include <type_traits>
#include <utility>

#include "core/Error.hpp"

// Storage layout. Arrays of at most kCompressAbove elements (32 KiB of doubles) are stored
// contiguously: most grains datasets are per-sample scalars and short series, for which a
// chunk index and a filter pipeline would cost more bytes than deflate saves and an extra
// seek on every read. Longer arrays (particle states, long series) are chunked in blocks of
// about kChunkBytes, small enough to sit whole in HDF5's default 1 MiB chunk cache and large
// enough that the per-chunk index stays negligible, and deflated at level 1: it is the
// cheapest level, and higher levels gain little on noisy doubles at several times the cost.

namespace grains {

static_assert(std::is_same_v<hid_t, std::int64_t>, "Hdf5File stores hid_t as std::int64_t");

namespace {

constexpr std::size_t kChunkBytes = 256 * 1024;

// Owns one HDF5 identifier and releases it with the matching H5?close.
class Handle {
  public:
    using Closer = herr_t (*)(hid_t);
    Handle(hid_t id, Closer closer) : id_(id), closer_(closer) {}
    ~Handle() {
        if (id_ >= 0) closer_(id_);
    }
    Handle(Handle&& other) noexcept
        : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
    Handle& operator=(Handle&& other) noexcept {
        if (this != &other) {
            if (id_ >= 0) closer_(id_);
            id_ = std::exchange(other.id_, H5I_INVALID_HID);
            closer_ = other.closer_;
        }
        return *this;
    }
    Handle(const Handle&) = delete;
    Handle& operator=(const Handle&) = delete;
    hid_t get() const { return id_; }
    bool valid() const { return id_ >= 0; }

  private:
    hid_t id_;
    Closer closer_;
};

// Holds the library lock for one wrapper call, and makes sure this thread's error stack
// does not print (in thread-safe builds each thread has its own stack and settings).
class Guard {
  public:
    Guard() : lock_(Hdf5File::libraryMutex()) {
        // HDF5 1.10 keeps a file whose close failed (a full disk) half open and crashes
        // closing it again in its exit handler; every file here is closed explicitly, so
        // the handler is not needed. Must precede the library's initialisation.
        static const bool noExitHandler = (H5dont_atexit(), true);
        (void)noExitHandler;
        thread_local bool silenced = false;
        if (!silenced) {
            H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
            silenced = true;
        }
    }

  private:
    std::lock_guard<std::recursive_mutex> lock_;
};

herr_t takeInnermost(unsigned n, const H5E_error2_t* err, void* out) {
    if (n == 0 && err->desc != nullptr) *static_cast<std::string*>(out) = err->desc;
    return 0;
}

// The innermost message of the HDF5 error stack, as " (HDF5: ...)" on one line.
std::string hdf5Reason() {
    std::string desc;
    H5Ewalk2(H5E_DEFAULT, H5E_WALK_UPWARD, takeInnermost, &desc);
    H5Eclear2(H5E_DEFAULT);
    std::replace(desc.begin(), desc.end(), '\n', ' ');
    // System errors come as "what failed: time = ..., errno = 28, error message = '...', ..."
    // with buffer addresses and offsets; keep the failure and the system's message.
    const std::string marker = "error message = '";
    if (auto at = desc.find(marker); at != std::string::npos) {
        std::size_t from = at + marker.size();
        std::size_t to = desc.find('\'', from);
        desc = desc.substr(0, desc.find(':')) + ": " + desc.substr(from, to - from);
    }
    return desc.empty() ? std::string() : " (HDF5: " + desc + ")";
}

// Path components with empty ones dropped: "/a//b/" -> {a, b}.
std::vector<std::string> components(const std::string& path) {
    std::vector<std::string> parts;
    std::size_t start = 0;
    while (start <= path.size()) {
        std::size_t slash = path.find('/', start);
        if (slash == std::string::npos) slash = path.size();
        if (slash > start) parts.push_back(path.substr(start, slash - start));
        start = slash + 1;
    }
    return parts;
}

std::string joinFirst(const std::vector<std::string>& parts, std::size_t k) {
    std::string out;
    for (std::size_t i = 0; i < k; ++i) out += "/" + parts[i];
    return out.empty() ? std::string("/") : out;
}

std::string normalised(const std::string& path) {
    auto parts = components(path);
    return joinFirst(parts, parts.size());
}

// H5I_GROUP, H5I_DATASET, ..., or H5I_BADID when nothing usable is there.
H5I_type_t objectType(hid_t file, const std::string& path) {
    if (path == "/") return H5I_GROUP;
    auto parts = components(path);
    for (std::size_t k = 1; k <= parts.size(); ++k) {
        std::string prefix = joinFirst(parts, k);
        if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) break;
        Handle object(H5Oopen(file, prefix.c_str(), H5P_DEFAULT), H5Oclose);
        if (!object.valid()) break;
        H5I_type_t type = H5Iget_type(object.get());
        if (k == parts.size()) return type;
        if (type != H5I_GROUP) break;
    }
    H5Eclear2(H5E_DEFAULT);
    return H5I_BADID;
}

// Creates the groups named by the first `count` components, like mkdir -p.
void makeGroups(hid_t file, const std::string& filePath, const std::vector<std::string>& parts,
                std::size_t count) {
    for (std::size_t k = 1; k <= count; ++k) {
        std::string prefix = joinFirst(parts, k);
        H5I_type_t type = objectType(file, prefix);
        if (type == H5I_GROUP) continue;
        if (type != H5I_BADID || H5Lexists(file, prefix.c_str(), H5P_DEFAULT) > 0)
            throw RunError(filePath + ": " + prefix + " exists and is not a group");
        H5Eclear2(H5E_DEFAULT);
        Handle group(H5Gcreate2(file, prefix.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                     H5Gclose);
        if (!group.valid())
            throw RunError(filePath + ": cannot create group " + prefix + hdf5Reason());
    }
}

enum class Kind { Double, Int64, Uint8 };

const char* kindName(Kind kind) {
    switch (kind) {
        case Kind::Double:
            return "a double";
        case Kind::Int64:
            return "an int64";
        case Kind::Uint8:
            return "a uint8";
    }
    return "?";
}

hid_t memoryType(Kind kind) {
    switch (kind) {
        case Kind::Double:
            return H5T_NATIVE_DOUBLE;
        case Kind::Int64:
            return H5T_NATIVE_INT64;
        case Kind::Uint8:
            return H5T_NATIVE_UINT8;
    }
    return H5T_NATIVE_DOUBLE;
}

hid_t fileType(Kind kind) {
    switch (kind) {
        case Kind::Double:
            return H5T_IEEE_F64LE;
        case Kind::Int64:
            return H5T_STD_I64LE;
        case Kind::Uint8:
            return H5T_STD_U8LE;
    }
    return H5T_IEEE_F64LE;
}

std::size_t elementBytes(Kind kind) {
    return kind == Kind::Uint8 ? 1 : 8;
}

// Whether a stored type converts to `kind` without loss; HDF5 would otherwise convert
// silently (doubles truncated to integers, int64 clipped to uint8).
bool convertsLosslessly(hid_t stored, Kind kind) {
    H5T_class_t cls = H5Tget_class(stored);
    std::size_t size = H5Tget_size(stored);
    H5T_sign_t sign = cls == H5T_INTEGER ? H5Tget_sign(stored) : H5T_SGN_ERROR;
    switch (kind) {
        case Kind::Double:
            return cls == H5T_FLOAT && size <= 8;
        case Kind::Int64:
            return cls == H5T_INTEGER && (size < 8 || (size == 8 && sign == H5T_SGN_2));
        case Kind::Uint8:
            return cls == H5T_INTEGER && size == 1 && sign == H5T_SGN_NONE;
    }
    return false;
}

}  // namespace

std::recursive_mutex& Hdf5File::libraryMutex() {
    static std::recursive_mutex mutex;
    return mutex;
}

Hdf5File::Hdf5File(std::string path, Mode mode) : path_(std::move(path)) {
    Guard guard;
    Handle fapl(H5Pcreate(H5P_FILE_ACCESS), H5Pclose);
#if H5_VERSION_GE(1, 10, 7)
    // Lock where the file system supports it, and carry on where it does not (some network
    // mounts), instead of refusing every file there.
    H5Pset_file_locking(fapl.get(), true, true);
#endif
    std::error_code ec;
    bool present = std::filesystem::exists(path_, ec);
    if (mode == Mode::Create || mode == Mode::CreateTruncate) {
        if (mode == Mode::Create && present)
            throw InputError(path_ + ": already exists (refusing to overwrite)");
        unsigned flags = mode == Mode::Create ? H5F_ACC_EXCL : H5F_ACC_TRUNC;
        id_ = H5Fcreate(path_.c_str(), flags, H5P_DEFAULT, fapl.get());
        if (id_ < 0) throw RunError(path_ + ": cannot create HDF5 file" + hdf5Reason());
        writable_ = true;
        return;
    }
    if (!present) throw InputError(path_ + ": no such file");
    htri_t isHdf5 = H5Fis_hdf5(path_.c_str());
    if (isHdf5 == 0) throw InputError(path_ + ": not an HDF5 file");
    if (isHdf5 < 0) throw InputError(path_ + ": cannot read" + hdf5Reason());
    writable_ = mode == Mode::ReadWrite;
    id_ = H5Fopen(path_.c_str(), writable_ ? H5F_ACC_RDWR : H5F_ACC_RDONLY, fapl.get());
    if (id_ < 0) throw InputError(path_ + ": cannot open HDF5 file" + hdf5Reason());
}

Hdf5File::~Hdf5File() {
    if (id_ < 0) return;
    Guard guard;
    H5Fclose(id_);
}

Hdf5File::Hdf5File(Hdf5File&& other) noexcept
    : path_(std::move(other.path_)),
      id_(std::exchange(other.id_, H5I_INVALID_HID)),
      writable_(other.writable_) {}

Hdf5File& Hdf5File::operator=(Hdf5File&& other) noexcept {
    if (this != &other) {
        if (id_ >= 0) {
            Guard guard;
            H5Fclose(id_);
        }
        path_ = std::move(other.path_);
        id_ = std::exchange(other.id_, H5I_INVALID_HID);
        writable_ = other.writable_;
    }
    return *this;
}

std::string Hdf5File::where(const std::string& objectPath) const {
    return path_ + ": " + normalised(objectPath);
}

void Hdf5File::requireOpen() const {
    if (id_ < 0) throw RunError(path_ + ": HDF5 file is closed");
}

void Hdf5File::requireWritable(const std::string& objectPath) const {
    requireOpen();
    if (!writable_) throw RunError(where(objectPath) + ": file is open read-only");
}

void Hdf5File::createGroups(const std::string& groupPath) {
    Guard guard;
    requireWritable(groupPath);
    auto parts = components(groupPath);
    makeGroups(id_, path_, parts, parts.size());
}

bool Hdf5File::exists(const std::string& objectPath) const {
    Guard guard;
    requireOpen();
    return objectType(id_, objectPath) != H5I_BADID;
}

bool Hdf5File::isGroup(const std::string& objectPath) const {
    Guard guard;
    requireOpen();
    return objectType(id_, objectPath) == H5I_GROUP;
}

namespace {

herr_t collectName(hid_t, const char* name, const H5L_info_t*, void* out) {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
}

}  // namespace

std::vector<std::string> Hdf5File::children(const std::string& groupPath) const {
    Guard guard;
    requireOpen();
    std::string path = normalised(groupPath);
    H5I_type_t type = objectType(id_, path);
    if (type == H5I_BADID) throw InputError(path_ + ": no group " + path);
    if (type != H5I_GROUP) throw InputError(path_ + ": " + path + " is not a group");
    Handle group(H5Gopen2(id_, path.c_str(), H5P_DEFAULT), H5Gclose);
    if (!group.valid()) throw InputError(path_ + ": cannot open group " + path + hdf5Reason());
    std::vector<std::string> names;
    hsize_t index = 0;
    if (H5Literate(group.get(), H5_INDEX_NAME, H5_ITER_INC, &index, collectName, &names) < 0)
        throw InputError(path_ + ": cannot list group " + path + hdf5Reason());
    return names;
}

// ---- datasets ---------------------------------------------------------------------------

namespace {

struct DatasetRequest {
    const std::string& file;
    std::string path;
    Kind kind;
    int rank;
    hsize_t dims[2];
};

hsize_t elementCount(const DatasetRequest& r) {
    hsize_t n = 1;
    for (int i = 0; i < r.rank; ++i) n *= r.dims[i];
    return n;
}

// Creation properties: contiguous when small, chunked + deflate 1 when large (see top).
Handle creationProperties(const DatasetRequest& r) {
    Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    if (!dcpl.valid()) throw RunError(r.file + ": cannot create dataset properties" + hdf5Reason());
    if (elementCount(r) <= Hdf5File::kCompressAbove) return dcpl;
    hsize_t perChunk = std::max<hsize_t>(1, kChunkBytes / elementBytes(r.kind));
    hsize_t chunk[2] = {0, 0};
    if (r.rank == 1) {
        chunk[0] = std::min(r.dims[0], perChunk);
    } else {
        chunk[1] = std::min(r.dims[1], perChunk);  // whole rows unless rows are huge
        chunk[0] = std::clamp<hsize_t>(perChunk / chunk[1], 1, r.dims[0]);
    }
    if (H5Pset_chunk(dcpl.get(), r.rank, chunk) < 0 || H5Pset_deflate(dcpl.get(), 1) < 0)
        throw RunError(r.file + ": " + r.path + ": cannot set chunking" + hdf5Reason());
    return dcpl;
}

// True when `dataset` already has the requested type and shape, so it can be rewritten.
bool sameLayout(hid_t dataset, const DatasetRequest& r) {
    Handle type(H5Dget_type(dataset), H5Tclose);
    Handle space(H5Dget_space(dataset), H5Sclose);
    if (!type.valid() || !space.valid()) return false;
    if (H5Tequal(type.get(), fileType(r.kind)) <= 0) return false;
    if (H5Sget_simple_extent_ndims(space.get()) != r.rank) return false;
    hsize_t dims[2] = {0, 0};
    H5Sget_simple_extent_dims(space.get(), dims, nullptr);
    return std::equal(dims, dims + r.rank, r.dims);
}

void writeDataset(hid_t file, const DatasetRequest& r, const void* data) {
    auto parts = components(r.path);
    if (parts.empty()) throw RunError(r.file + ": cannot write a dataset at /");
    std::string where = r.file + ": " + r.path;
    H5I_type_t existing = objectType(file, r.path);
    if (existing == H5I_GROUP) throw RunError(where + " is a group, cannot write a dataset");
    Handle dataset(H5I_INVALID_HID, H5Dclose);
    if (existing == H5I_DATASET) {
        Handle old(H5Dopen2(file, r.path.c_str(), H5P_DEFAULT), H5Dclose);
        if (old.valid() && sameLayout(old.get(), r)) {
            dataset = std::move(old);
        } else {
            // Unlinking leaves the old bytes as unreachable space in the file; replacing a
            // dataset by one of another shape is rare enough not to warrant h5repack.
            old = Handle(H5I_INVALID_HID, H5Dclose);
            if (H5Ldelete(file, r.path.c_str(), H5P_DEFAULT) < 0)
                throw RunError(where + ": cannot replace the existing dataset" + hdf5Reason());
        }
    } else if (existing != H5I_BADID) {
        throw RunError(where + " exists and is not a dataset");
    }
    if (!dataset.valid()) {
        Handle space(H5Screate_simple(r.rank, r.dims, nullptr), H5Sclose);
        Handle dcpl = creationProperties(r);
        if (!space.valid()) throw RunError(where + ": cannot make a dataspace" + hdf5Reason());
        makeGroups(file, r.file, parts, parts.size() - 1);
        dataset = Handle(H5Dcreate2(file, r.path.c_str(), fileType(r.kind), space.get(),
                                    H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                         H5Dclose);
        if (!dataset.valid()) throw RunError(where + ": cannot create dataset" + hdf5Reason());
    }
    // HDF5 refuses a null buffer even for an empty selection, and there is nothing to write.
    if (elementCount(r) > 0 &&
        H5Dwrite(dataset.get(), memoryType(r.kind), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        throw RunError(where + ": cannot write dataset" + hdf5Reason());
}

// Opens a dataset for reading and checks its type and rank; returns its dimensions.
Handle openForRead(hid_t file, DatasetRequest& r) {
    std::string where = r.file + ": " + r.path;
    H5I_type_t type = objectType(file, r.path);
    if (type == H5I_BADID) throw InputError(r.file + ": no dataset " + r.path);
    if (type != H5I_DATASET) throw InputError(where + " is not a dataset");
    Handle dataset(H5Dopen2(file, r.path.c_str(), H5P_DEFAULT), H5Dclose);
    if (!dataset.valid()) throw InputError(where + ": cannot open dataset" + hdf5Reason());
    Handle stored(H5Dget_type(dataset.get()), H5Tclose);
    if (!stored.valid() || !convertsLosslessly(stored.get(), r.kind))
        throw InputError(where + ": not " + std::string(kindName(r.kind)) + " dataset");
    Handle space(H5Dget_space(dataset.get()), H5Sclose);
    int rank = space.valid() ? H5Sget_simple_extent_ndims(space.get()) : -1;
    if (rank != r.rank)
        throw InputError(where + ": has rank " + std::to_string(rank) + ", expected " +
                         std::to_string(r.rank));
    H5Sget_simple_extent_dims(space.get(), r.dims, nullptr);
    return dataset;
}

void readDataset(hid_t dataset, const DatasetRequest& r, void* data) {
    if (elementCount(r) > 0 &&
        H5Dread(dataset, memoryType(r.kind), H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
        throw InputError(r.file + ": " + r.path + ": cannot read dataset" + hdf5Reason());
}

template <class T>
std::vector<T> readArray(hid_t file, const std::string& filePath, const std::string& path,
                         Kind kind) {
    DatasetRequest r{filePath, normalised(path), kind, 1, {0, 0}};
    Handle dataset = openForRead(file, r);
    std::vector<T> values(r.dims[0]);
    readDataset(dataset.get(), r, values.data());
    return values;
}

}  // namespace

void Hdf5File::writeDoubleArray(const std::string& datasetPath, std::span<const double> values) {
    Guard guard;
    requireWritable(datasetPath);
    writeDataset(id_, {path_, normalised(datasetPath), Kind::Double, 1, {values.size(), 0}},
                 values.data());
}

void Hdf5File::writeInt64Array(const std::string& datasetPath,
                               std::span<const std::int64_t> values) {
    Guard guard;
    requireWritable(datasetPath);
    writeDataset(id_, {path_, normalised(datasetPath), Kind::Int64, 1, {values.size(), 0}},
                 values.data());
}

void Hdf5File::writeUint8Array(const std::string& datasetPath,
                               std::span<const std::uint8_t> values) {
    Guard guard;
    requireWritable(datasetPath);
    writeDataset(id_, {path_, normalised(datasetPath), Kind::Uint8, 1, {values.size(), 0}},
                 values.data());
}

void Hdf5File::writeDoubleMatrix(const std::string& datasetPath, std::span<const double> rowMajor,
                                 std::size_t rows, std::size_t cols) {
    Guard guard;
    requireWritable(datasetPath);
    if (rowMajor.size() != rows * cols)
        throw RunError(where(datasetPath) + ": a " + std::to_string(rows) + " x " +
                       std::to_string(cols) + " matrix needs " + std::to_string(rows * cols) +
                       " values, got " + std::to_string(rowMajor.size()));
    writeDataset(id_, {path_, normalised(datasetPath), Kind::Double, 2, {rows, cols}},
                 rowMajor.data());
}

std::vector<double> Hdf5File::readDoubleArray(const std::string& datasetPath) const {
    Guard guard;
    requireOpen();
    return readArray<double>(id_, path_, datasetPath, Kind::Double);
}

std::vector<std::int64_t> Hdf5File::readInt64Array(const std::string& datasetPath) const {
    Guard guard;
    requireOpen();
    return readArray<std::int64_t>(id_, path_, datasetPath, Kind::Int64);
}

std::vector<std::uint8_t> Hdf5File::readUint8Array(const std::string& datasetPath) const {
    Guard guard;
    requireOpen();
    return readArray<std::uint8_t>(id_, path_, datasetPath, Kind::Uint8);
}

Hdf5Matrix Hdf5File::readDoubleMatrix(const std::string& datasetPath) const {
    Guard guard;
    requireOpen();
    DatasetRequest r{path_, normalised(datasetPath), Kind::Double, 2, {0, 0}};
    Handle dataset = openForRead(id_, r);
    Hdf5Matrix m;
    m.rows = r.dims[0];
    m.cols = r.dims[1];
    m.values.resize(m.rows * m.cols);
    readDataset(dataset.get(), r, m.values.data());
    return m;
}

// ---- attributes -------------------------------------------------------------------------

namespace {

// Replaces attribute `name` on `object` with a scalar of `type` holding *value.
void writeAttribute(hid_t file, const std::string& where, const std::string& object,
                    const std::string& name, hid_t fileType, hid_t memType, const void* value) {
    if (objectType(file, object) == H5I_BADID)
        throw RunError(where + ": no object to attach attribute '" + name + "' to");
    htri_t present = H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT);
    if (present > 0 && H5Adelete_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) < 0)
        throw RunError(where + ": cannot replace attribute '" + name + "'" + hdf5Reason());
    Handle space(H5Screate(H5S_SCALAR), H5Sclose);
    Handle attr(H5Acreate_by_name(file, object.c_str(), name.c_str(), fileType, space.get(),
                                  H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    if (!attr.valid() || H5Awrite(attr.get(), memType, value) < 0)
        throw RunError(where + ": cannot write attribute '" + name + "'" + hdf5Reason());
}

// Opens a one-element attribute for reading.
Handle openAttribute(hid_t file, const std::string& where, const std::string& object,
                     const std::string& name) {
    if (objectType(file, object) == H5I_BADID) throw InputError(where + ": no such object");
    if (H5Aexists_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT) <= 0)
        throw InputError(where + ": no attribute '" + name + "'");
    Handle attr(H5Aopen_by_name(file, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
                H5Aclose);
    if (!attr.valid())
        throw InputError(where + ": cannot open attribute '" + name + "'" + hdf5Reason());
    Handle space(H5Aget_space(attr.get()), H5Sclose);
    if (!space.valid() || H5Sget_simple_extent_npoints(space.get()) != 1)
        throw InputError(where + ": attribute '" + name + "' is not a scalar");
    return attr;
}

void readNumericAttribute(hid_t file, const std::string& where, const std::string& object,
                          const std::string& name, Kind kind, void* value) {
    Handle attr = openAttribute(file, where, object, name);
    Handle stored(H5Aget_type(attr.get()), H5Tclose);
    if (!stored.valid() || !convertsLosslessly(stored.get(), kind))
        throw InputError(where + ": attribute '" + name + "' is not " + kindName(kind));
    if (H5Aread(attr.get(), memoryType(kind), value) < 0)
        throw InputError(where + ": cannot read attribute '" + name + "'" + hdf5Reason());
}

}  // namespace

void Hdf5File::writeStringAttribute(const std::string& objectPath, const std::string& name,
                                    const std::string& value) {
    Guard guard;
    requireWritable(objectPath);
    Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
    if (!type.valid() || H5Tset_size(type.get(), H5T_VARIABLE) < 0 ||
        H5Tset_cset(type.get(), H5T_CSET_UTF8) < 0)
        throw RunError(where(objectPath) + ": cannot make a string type" + hdf5Reason());
    const char* text = value.c_str();
    writeAttribute(id_, where(objectPath), normalised(objectPath), name, type.get(), type.get(),
                   &text);
}

namespace {
herr_t collectAttributeName(hid_t, const char* name, const H5A_info_t*, void* out) {
    static_cast<std::vector<std::string>*>(out)->emplace_back(name);
    return 0;
}
}  // namespace

std::vector<std::string> Hdf5File::attributeNames(const std::string& objectPath) const {
    Guard guard;
    requireOpen();
    const std::string path = normalised(objectPath);
    if (objectType(id_, path) == H5I_BADID) throw InputError(path_ + ": no object " + path);
    std::vector<std::string> names;
    hsize_t index = 0;
    if (H5Aiterate_by_name(id_, path.c_str(), H5_INDEX_NAME, H5_ITER_INC, &index,
                           collectAttributeName, &names, H5P_DEFAULT) < 0)
        throw InputError(path_ + ": cannot list the attributes of " + path + hdf5Reason());
    return names;
}

void Hdf5File::copyFrom(const Hdf5File& source, const std::string& sourcePath,
                        const std::string& destPath) {
    Guard guard;
    requireWritable(destPath);
    source.requireOpen();
    if (H5Ocopy(source.id_, normalised(sourcePath).c_str(), id_, normalised(destPath).c_str(),
                H5P_DEFAULT, H5P_DEFAULT) < 0)
        throw RunError(where(destPath) + ": cannot copy " + source.where(sourcePath) +
                       hdf5Reason());
}

void Hdf5File::writeDoubleAttribute(const std::string& objectPath, const std::string& name,
                                    double value) {
    Guard guard;
    requireWritable(objectPath);
    writeAttribute(id_, where(objectPath), normalised(objectPath), name, fileType(Kind::Double),
                   memoryType(Kind::Double), &value);
}

void Hdf5File::writeInt64Attribute(const std::string& objectPath, const std::string& name,
                                   std::int64_t value) {
    Guard guard;
    requireWritable(objectPath);
    writeAttribute(id_, where(objectPath), normalised(objectPath), name, fileType(Kind::Int64),
                   memoryType(Kind::Int64), &value);
}

bool Hdf5File::hasAttribute(const std::string& objectPath, const std::string& name) const {
    Guard guard;
    requireOpen();
    std::string object = normalised(objectPath);
    if (objectType(id_, object) == H5I_BADID) return false;
    htri_t present = H5Aexists_by_name(id_, object.c_str(), name.c_str(), H5P_DEFAULT);
    if (present < 0) throw InputError(where(object) + ": cannot query attributes" + hdf5Reason());
    return present > 0;
}

std::string Hdf5File::readStringAttribute(const std::string& objectPath,
                                          const std::string& name) const {
    Guard guard;
    requireOpen();
    std::string at = where(objectPath);
    Handle attr = openAttribute(id_, at, normalised(objectPath), name);
    Handle stored(H5Aget_type(attr.get()), H5Tclose);
    if (!stored.valid() || H5Tget_class(stored.get()) != H5T_STRING)
        throw InputError(at + ": attribute '" + name + "' is not a string");
    Handle memType(H5Tcopy(stored.get()), H5Tclose);  // same size, padding and character set
    if (!memType.valid()) throw InputError(at + ": cannot copy a string type" + hdf5Reason());
    if (H5Tis_variable_str(stored.get()) > 0) {
        char* text = nullptr;
        if (H5Aread(attr.get(), memType.get(), &text) < 0)
            throw InputError(at + ": cannot read attribute '" + name + "'" + hdf5Reason());
        std::string value = text != nullptr ? std::string(text) : std::string();
        H5free_memory(text);
        return value;
    }
    std::string buffer(H5Tget_size(stored.get()), '\0');
    if (H5Aread(attr.get(), memType.get(), buffer.data()) < 0)
        throw InputError(at + ": cannot read attribute '" + name + "'" + hdf5Reason());
    // Fixed-length strings are NUL-terminated, NUL-padded or space-padded.
    if (H5Tget_strpad(stored.get()) == H5T_STR_SPACEPAD) {
        buffer.erase(buffer.find_last_not_of(' ') + 1);
    } else if (auto nul = buffer.find('\0'); nul != std::string::npos) {
        buffer.erase(nul);
    }
    return buffer;
}

double Hdf5File::readDoubleAttribute(const std::string& objectPath, const std::string& name) const {
    Guard guard;
    requireOpen();
    double value = 0.0;
    readNumericAttribute(id_, where(objectPath), normalised(objectPath), name, Kind::Double,
                         &value);
    return value;
}

std::int64_t Hdf5File::readInt64Attribute(const std::string& objectPath,
                                          const std::string& name) const {
    Guard guard;
    requireOpen();
    std::int64_t value = 0;
    readNumericAttribute(id_, where(objectPath), normalised(objectPath), name, Kind::Int64, &value);
    return value;
}

// ---- file -------------------------------------------------------------------------------

void Hdf5File::flush() {
    Guard guard;
    requireOpen();
    if (H5Fflush(id_, H5F_SCOPE_GLOBAL) < 0)
        throw RunError(path_ + ": flush failed" + hdf5Reason());
}

void Hdf5File::close() {
    Guard guard;
    if (id_ < 0) return;
    herr_t status = H5Fclose(std::exchange(id_, H5I_INVALID_HID));
    if (status < 0) throw RunError(path_ + ": close failed" + hdf5Reason());
}

}  // namespace grains
