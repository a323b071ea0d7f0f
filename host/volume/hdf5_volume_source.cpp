// The only translation unit that includes libhdf5. Every HDF5 call runs under one process-wide
// mutex: the C library keeps global state (its id tables, caches and error stacks) and is safe
// from several threads only when built --enable-threadsafe. Debian's is (H5_HAVE_THREADSAFE),
// and then it takes a global lock of its own anyway, so ours costs nothing there and keeps
// concurrent VolumeSource::read calls (the agents' brick threads) correct on any build.
#include "host/volume/hdf5_volume_source.h"

#include <hdf5.h>

#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "host/error.h"
#include "host/volume/value_range.h"
#include "host/volume/volume_checks.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

constexpr std::int64_t kMaxAxis = std::int64_t{1} << 31;  // contract §1
// libhdf5 allocates one whole chunk to read any part of it: a header claiming a larger chunk
// is refused before it can size that allocation.
constexpr std::int64_t kMaxChunkBytes = std::int64_t{1} << 30;
// The per-dataset decoded-chunk cache (libhdf5's default is 1 MiB, less than the 8 chunks a
// brick with ghost layers usually touches).
constexpr std::size_t kChunkCacheBytes = std::size_t{32} << 20;

std::mutex& hdf5_mutex() {
  static std::mutex m;
  return m;
}

// Holds the library for one sequence of calls. Automatic error printing is switched off each
// time: in a threadsafe build that setting belongs to the calling thread.
struct Hdf5Lock {
  std::lock_guard<std::mutex> guard{hdf5_mutex()};
  Hdf5Lock() { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); }
};

// The descriptions on the library's error stack, innermost last ("can't open file; ...").
std::string hdf5_error() {
  std::string text;
  H5Ewalk2(
      H5E_DEFAULT, H5E_WALK_UPWARD,
      [](unsigned, const H5E_error2_t* e, void* out) -> herr_t {
        auto& s = *static_cast<std::string*>(out);
        if (e->desc && *e->desc && s.size() < 400) s += (s.empty() ? "" : "; ") + std::string(e->desc);
        return 0;
      },
      &text);
  H5Eclear2(H5E_DEFAULT);
  return text.empty() ? "libhdf5 gave no reason" : text;
}

// An HDF5 id closed by its own close function; closed under the caller's Hdf5Lock.
class Id {
 public:
  Id() = default;
  Id(hid_t id, herr_t (*close)(hid_t)) : id_(id), close_(close) {}
  Id(Id&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = H5I_INVALID_HID; }
  Id& operator=(Id&& o) noexcept {
    std::swap(id_, o.id_);
    std::swap(close_, o.close_);
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() {
    if (id_ >= 0 && close_) close_(id_);
  }
  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }

 private:
  hid_t id_ = H5I_INVALID_HID;
  herr_t (*close_)(hid_t) = nullptr;
};

std::string type_name(hid_t type) {
  const H5T_class_t c = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  switch (c) {
    case H5T_INTEGER:
      return std::string(H5Tget_sign(type) == H5T_SGN_NONE ? "uint" : "int") + std::to_string(size * 8);
    case H5T_FLOAT:
      return "float" + std::to_string(size * 8);
    case H5T_STRING:
      return "string";
    case H5T_COMPOUND:
      return "compound";
    case H5T_ENUM:
      return "enum";
    case H5T_ARRAY:
      return "array";
    case H5T_VLEN:
      return "variable-length";
    default:
      return "an HDF5 class " + std::to_string(int(c)) + " type";
  }
}

std::optional<VoxelType> voxel_type_of(hid_t type) {
  const H5T_class_t c = H5Tget_class(type);
  const std::size_t size = H5Tget_size(type);
  if (c == H5T_INTEGER) {
    const bool is_unsigned = H5Tget_sign(type) == H5T_SGN_NONE;
    if (size == 1 && is_unsigned) return VoxelType::UInt8;
    if (size == 2) return is_unsigned ? VoxelType::UInt16 : VoxelType::Int16;
  }
  if (c == H5T_FLOAT && size == 4) return VoxelType::Float32;
  return std::nullopt;
}

// libhdf5 converts from the file's byte order to these as it reads.
hid_t memory_type(VoxelType t) {
  switch (t) {
    case VoxelType::UInt8:
      return H5T_NATIVE_UINT8;
    case VoxelType::UInt16:
      return H5T_NATIVE_UINT16;
    case VoxelType::Int16:
      return H5T_NATIVE_INT16;
    case VoxelType::Float32:
      return H5T_NATIVE_FLOAT;
  }
  return H5T_NATIVE_UINT8;
}

// Every dataset in the file, by path, and its rank (for "which dataset?" messages).
struct DatasetEntry {
  std::string path;
  int rank;
};

std::vector<DatasetEntry> list_datasets(hid_t file) {
  std::vector<DatasetEntry> out;
  H5Ovisit(
      file, H5_INDEX_NAME, H5_ITER_NATIVE,
      [](hid_t root, const char* name, const H5O_info_t* info, void* data) -> herr_t {
        auto& list = *static_cast<std::vector<DatasetEntry>*>(data);
        if (info->type != H5O_TYPE_DATASET) return 0;
        int rank = -1;
        const Id d(H5Dopen2(root, name, H5P_DEFAULT), H5Dclose);
        if (d.valid()) {
          const Id space(H5Dget_space(d.get()), H5Sclose);
          if (space.valid()) rank = H5Sget_simple_extent_ndims(space.get());
        }
        list.push_back({std::string("/") + name, rank});
        return list.size() >= 1000 ? 1 : 0;  // enough to name candidates; stops a huge walk
      },
      &out);
  H5Eclear2(H5E_DEFAULT);
  return out;
}

// A numeric attribute of exactly 3 values, HDF5's [z][y][x] order, as our (x, y, z).
std::optional<glm::dvec3> attribute_zyx(hid_t dataset, const char* name, const std::string& what) {
  if (H5Aexists(dataset, name) <= 0) return std::nullopt;
  const Id attr(H5Aopen(dataset, name, H5P_DEFAULT), H5Aclose);
  if (!attr.valid()) throw Error(what + ": attribute '" + name + "': " + hdf5_error());
  const Id type(H5Aget_type(attr.get()), H5Tclose);
  const Id space(H5Aget_space(attr.get()), H5Sclose);
  const H5T_class_t c = H5Tget_class(type.get());
  if ((c != H5T_INTEGER && c != H5T_FLOAT) || H5Sget_simple_extent_npoints(space.get()) != 3)
    throw Error(what + ": attribute '" + name + "' must hold 3 numbers (z, y, x), it holds " +
                std::to_string(H5Sget_simple_extent_npoints(space.get())) + " of type " + type_name(type.get()));
  double v[3] = {0, 0, 0};
  if (H5Aread(attr.get(), H5T_NATIVE_DOUBLE, v) < 0) throw Error(what + ": attribute '" + name + "': " + hdf5_error());
  return glm::dvec3(v[2], v[1], v[0]);
}

class Hdf5VolumeSource final : public VolumeSource {
 public:
  explicit Hdf5VolumeSource(const VolumeSpec& spec);
  ~Hdf5VolumeSource() override {
    const Hdf5Lock lock;
    dataset_ = Id();
    file_ = Id();
  }

  const VolumeInfo& info() const override { return info_; }
  void read(const GridBox& box, std::span<std::byte> dst) const override;
  ValueRange default_window() const override { return window_.get(*this); }
  std::string describe() const override {
    return path_.filename().string() + ":" + dataset_name_ + " " + dims_string(info_.dims) + " " +
           std::string(to_string(info_.type));
  }

 private:
  fs::path path_;
  std::string dataset_name_;
  std::string label_;  // "file PATH: dataset /NAME", for errors
  VolumeInfo info_;
  Id file_;
  Id dataset_;
  CachedValueRange window_;
};

Hdf5VolumeSource::Hdf5VolumeSource(const VolumeSpec& spec) : path_(spec.path), dataset_name_(spec.dataset) {
  const std::string file_label = "file " + path_.string();
  std::error_code ec;
  const auto file_bytes = static_cast<std::int64_t>(fs::file_size(path_, ec));
  if (ec) throw Error(file_label + ": cannot read its size: " + ec.message());
  // Ids are locals until the end, so that a throw closes them while the lock is still held.
  const Hdf5Lock lock;
  if (H5Fis_hdf5(path_.c_str()) <= 0) {
    H5Eclear2(H5E_DEFAULT);
    throw Error(file_label + ": not an HDF5 file (no HDF5 signature)");
  }
  Id file(H5Fopen(path_.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!file.valid()) throw Error(file_label + ": cannot open as HDF5: " + hdf5_error());

  if (dataset_name_.empty()) {
    std::vector<std::string> three_d;
    std::string all;
    for (const DatasetEntry& d : list_datasets(file.get())) {
      if (d.rank == 3) three_d.push_back(d.path);
      if (all.size() < 300) all += (all.empty() ? "" : ", ") + d.path + " (" + std::to_string(d.rank) + "-D)";
    }
    if (three_d.size() != 1) {
      std::string names;
      for (const std::string& n : three_d)
        if (names.size() < 300) names += (names.empty() ? "" : ", ") + n;
      throw Error(
          file_label + ": " +
          (three_d.empty()
               ? "no 3-D dataset" + (all.empty() ? std::string(" (no dataset at all)") : " (it has " + all + ")")
               : std::to_string(three_d.size()) + " 3-D datasets (" + names + "): name one with \"dataset\""));
    }
    dataset_name_ = three_d.front();
  }
  label_ = file_label + ": dataset " + dataset_name_;

  // H5Lexists on each prefix in turn (it fails, rather than says no, on a missing middle
  // link), so the message names the first missing part.
  std::string prefix;
  for (std::size_t at = 0; at < dataset_name_.size();) {
    std::size_t end = dataset_name_.find('/', at + 1);
    if (end == std::string::npos) end = dataset_name_.size();
    prefix = dataset_name_.substr(0, end);
    at = end;
    if (prefix == "/") continue;
    if (H5Lexists(file.get(), prefix.c_str(), H5P_DEFAULT) <= 0) {
      H5Eclear2(H5E_DEFAULT);
      throw Error(label_ + ": no such path (" + prefix + " does not exist)");
    }
  }
  H5O_info_t object{};
  if (H5Oget_info_by_name(file.get(), dataset_name_.c_str(), &object, H5P_DEFAULT) < 0)
    throw Error(label_ + ": no such path: " + hdf5_error());
  if (object.type != H5O_TYPE_DATASET)
    throw Error(label_ + ": is " + (object.type == H5O_TYPE_GROUP ? "a group" : "not a dataset") +
                ", not a 3-D dataset");

  const Id dapl(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose);
  H5Pset_chunk_cache(dapl.get(), 12421, kChunkCacheBytes, 1.0);
  Id dataset(H5Dopen2(file.get(), dataset_name_.c_str(), dapl.get()), H5Dclose);
  if (!dataset.valid()) throw Error(label_ + ": cannot open: " + hdf5_error());

  const Id space(H5Dget_space(dataset.get()), H5Sclose);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank != 3) throw Error(label_ + ": is " + std::to_string(rank) + "-D, not a 3-D dataset");
  hsize_t shape[3] = {0, 0, 0};
  H5Sget_simple_extent_dims(space.get(), shape, nullptr);
  for (int a = 0; a < 3; ++a) {
    if (shape[2 - a] > hsize_t(kMaxAxis))
      throw Error(label_ + ": axis " + "xyz"[a] + " has " + std::to_string(shape[2 - a]) +
                  " points, more than 2^31 (contract §1)");
    info_.dims[a] = std::int64_t(shape[2 - a]);  // C order: the last HDF5 axis is x
  }

  const Id type(H5Dget_type(dataset.get()), H5Tclose);
  const auto vt = voxel_type_of(type.get());
  if (!vt)
    throw Error(label_ + ": voxel type " + type_name(type.get()) +
                " is not supported (one of: uint8, uint16, int16, float32)");
  info_.type = *vt;
  if (auto s = attribute_zyx(dataset.get(), "spacing", label_)) {
    info_.spacing = *s;
  } else if (auto um = attribute_zyx(dataset.get(), "element_size_um", label_)) {
    info_.spacing = *um;  // Fiji's and ilastik's name for it
  }
  if (auto o = attribute_zyx(dataset.get(), "origin", label_)) info_.origin = *o;
  apply_overrides(info_, spec);
  validate_info(info_, label_);
  const std::int64_t voxel_bytes = grid_bytes(info_.dims, info_.type, label_);

  const Id dcpl(H5Dget_create_plist(dataset.get()), H5Pclose);
  const H5D_layout_t layout = H5Pget_layout(dcpl.get());
  if (layout == H5D_CHUNKED) {
    hsize_t chunk[3] = {0, 0, 0};
    if (H5Pget_chunk(dcpl.get(), 3, chunk) != 3) throw Error(label_ + ": unreadable chunk shape: " + hdf5_error());
    std::int64_t bytes = std::int64_t(voxel_size(info_.type));
    for (hsize_t c : chunk) bytes = checked_mul(bytes, std::int64_t(c), label_);
    if (bytes > kMaxChunkBytes)
      throw Error(label_ + ": chunks of " + std::to_string(chunk[0]) + "x" + std::to_string(chunk[1]) + "x" +
                  std::to_string(chunk[2]) + " are " + std::to_string(bytes) + " bytes, more than " +
                  std::to_string(kMaxChunkBytes >> 20) + " MiB");
    const int filters = H5Pget_nfilters(dcpl.get());
    for (int i = 0; i < filters; ++i) {
      unsigned flags = 0;
      std::size_t nelmts = 0;
      char name[64] = {0};
      const H5Z_filter_t id =
          H5Pget_filter2(dcpl.get(), unsigned(i), &flags, &nelmts, nullptr, sizeof name, name, nullptr);
      if (id < 0 || H5Zfilter_avail(id) <= 0) {
        H5Eclear2(H5E_DEFAULT);
        throw Error(label_ + ": its chunks need HDF5 filter " + std::to_string(id) + " (" +
                    (name[0] ? name : "unnamed") + "), which this libhdf5 does not have");
      }
    }
  } else if (layout == H5D_CONTIGUOUS) {
    // The voxels lie in one run: it must lie inside the file (an unallocated dataset, never
    // written, reads as its fill value and has no run).
    const haddr_t at = H5Dget_offset(dataset.get());
    H5Eclear2(H5E_DEFAULT);
    if (at != HADDR_UNDEF && (at > haddr_t(file_bytes) || haddr_t(file_bytes) - at < haddr_t(voxel_bytes)))
      throw Error(label_ + ": truncated data: " + std::to_string(voxel_bytes) + " bytes at offset " +
                  std::to_string(at) + ", the file has " + std::to_string(file_bytes));
  } else if (layout != H5D_COMPACT) {
    throw Error(label_ + ": unsupported storage layout (virtual or unknown)");
  }
  file_ = std::move(file);
  dataset_ = std::move(dataset);
}

void Hdf5VolumeSource::read(const GridBox& box, std::span<std::byte> dst) const {
  const auto vs = static_cast<std::int64_t>(voxel_size(info_.type));
  if (box.empty() || dst.size() != static_cast<std::size_t>(box.count() * vs))
    throw Error(label_ + ": read buffer does not match the box");
  for (int a = 0; a < 3; ++a)
    if (box.lo[a] < 0 || box.hi[a] > info_.dims[a]) throw Error(label_ + ": read box outside the volume");
  // HDF5's axes are (z, y, x): the box's hyperslab in that order lands x fastest in dst.
  const hsize_t start[3] = {hsize_t(box.lo[2]), hsize_t(box.lo[1]), hsize_t(box.lo[0])};
  const hsize_t count[3] = {hsize_t(box.extent(2)), hsize_t(box.extent(1)), hsize_t(box.extent(0))};
  const Hdf5Lock lock;
  const Id file_space(H5Dget_space(dataset_.get()), H5Sclose);
  const Id memory_space(H5Screate_simple(3, count, nullptr), H5Sclose);
  if (!file_space.valid() || !memory_space.valid() ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
      H5Dread(dataset_.get(), memory_type(info_.type), memory_space.get(), file_space.get(), H5P_DEFAULT, dst.data()) <
          0)
    throw Error(label_ + ": cannot read grid points [" + std::to_string(box.lo[0]) + ", " + std::to_string(box.hi[0]) +
                ") x [" + std::to_string(box.lo[1]) + ", " + std::to_string(box.hi[1]) + ") x [" +
                std::to_string(box.lo[2]) + ", " + std::to_string(box.hi[2]) + "): " + hdf5_error());
}

}  // namespace

std::unique_ptr<VolumeSource> open_hdf5_volume(const VolumeSpec& spec) {
  return std::make_unique<Hdf5VolumeSource>(spec);
}

}  // namespace bc
