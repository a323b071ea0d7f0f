// The only translation unit that includes GDCM. gdcm::Scanner reads the header tags of every
// file in the folder (not their pixel data); gdcm::ImageReader then decodes the chosen series'
// slices (any transfer syntax GDCM has: raw, RLE, JPEG, JPEG 2000) one at a time.
#include "host/volume/dicom_volume_source.h"

#include <gdcmDirectory.h>
#include <gdcmImage.h>
#include <gdcmImageReader.h>
#include <gdcmReader.h>
#include <gdcmScanner.h>
#include <gdcmSequenceOfItems.h>
#include <gdcmTag.h>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <limits>
#include <map>
#include <optional>
#include <type_traits>
#include <vector>

#include "host/error.h"
#include "host/volume/memory_volume_source.h"
#include "host/volume/volume_checks.h"

namespace bc {
namespace {

namespace fs = std::filesystem;

const gdcm::Tag kSeriesUid(0x0020, 0x000e);
const gdcm::Tag kPosition(0x0020, 0x0032);     // ImagePositionPatient
const gdcm::Tag kOrientation(0x0020, 0x0037);  // ImageOrientationPatient
const gdcm::Tag kPixelSpacing(0x0028, 0x0030);
const gdcm::Tag kRows(0x0028, 0x0010);
const gdcm::Tag kColumns(0x0028, 0x0011);
const gdcm::Tag kFrames(0x0028, 0x0008);
const gdcm::Tag kSamples(0x0028, 0x0002);
const gdcm::Tag kBitsAllocated(0x0028, 0x0100);
const gdcm::Tag kBitsStored(0x0028, 0x0101);
const gdcm::Tag kRepresentation(0x0028, 0x0103);
const gdcm::Tag kIntercept(0x0028, 0x1052);
const gdcm::Tag kSlope(0x0028, 0x1053);

// More files than any one folder of slices holds; bounds the header scan.
constexpr std::size_t kMaxFiles = std::size_t{1} << 16;
// One slice is decoded whole (compressed data gives no size to check against before that).
constexpr std::int64_t kMaxSliceBytes = std::int64_t{1} << 30;

std::string trim(std::string s) {
  const auto not_space = [](unsigned char c) { return c != ' ' && c != '\0'; };
  s.erase(s.begin(), std::find_if(s.begin(), s.end(), not_space));
  s.erase(std::find_if(s.rbegin(), s.rend(), not_space).base(), s.end());
  return s;
}

// A DICOM multi-valued decimal string ("0.5\0.5"), or nullopt when absent or malformed.
std::optional<std::vector<double>> numbers(const char* text, std::size_t count) {
  if (!text) return std::nullopt;
  std::vector<double> out;
  std::string s(text);
  std::size_t at = 0;
  while (out.size() < count) {
    const std::size_t end = std::min(s.find('\\', at), s.size());
    const std::string part = trim(s.substr(at, end - at));
    char* stop = nullptr;
    const double v = std::strtod(part.c_str(), &stop);
    if (part.empty() || *stop != '\0' || !std::isfinite(v)) return std::nullopt;
    out.push_back(v);
    if (end >= s.size()) break;
    at = end + 1;
  }
  if (out.size() != count) return std::nullopt;
  return out;
}

struct Slice {
  std::string file;
  glm::dvec3 position{0.0};
  double along = 0.0;  // position along the slice normal
  double slope = 1.0, intercept = 0.0;
};

struct Series {
  std::string uid;
  std::vector<Slice> slices;
};

struct Plan {
  VolumeInfo info;
  std::vector<Slice> slices;  // in z order
  unsigned bits_allocated = 16;
  bool stored_signed = false;
  bool rescaled = false;  // slope/intercept change some value
};

std::string folder_label(const fs::path& dir) { return "dicom " + dir.string(); }

// The image files a DICOMDIR (PS3.10 media directory) lists: each IMAGE record's
// ReferencedFileID, its components joined under the DICOMDIR's folder. A component that could
// leave that folder ("..", ".", a separator, empty) or a listed file that is missing is refused
// naming the record's value: the DICOMDIR is as hostile as any other input.
std::vector<std::string> dicomdir_images(const fs::path& dicomdir) {
  const std::string label = "DICOMDIR " + dicomdir.string();
  gdcm::Reader reader;
  reader.SetFileName(dicomdir.c_str());
  if (!reader.Read()) throw Error(label + ": not a DICOM file GDCM can read");
  const gdcm::DataSet& ds = reader.GetFile().GetDataSet();
  const gdcm::Tag kRecords(0x0004, 0x1220), kRecordType(0x0004, 0x1430), kFileId(0x0004, 0x1500);
  if (!ds.FindDataElement(kRecords)) throw Error(label + ": not a DICOMDIR (no directory record sequence)");
  const gdcm::SmartPointer<gdcm::SequenceOfItems> records = ds.GetDataElement(kRecords).GetValueAsSQ();
  if (!records) throw Error(label + ": its directory record sequence cannot be read");
  const auto value = [](const gdcm::DataSet& item, const gdcm::Tag& t) {
    if (!item.FindDataElement(t)) return std::string();
    const gdcm::ByteValue* v = item.GetDataElement(t).GetByteValue();
    return v ? trim(std::string(v->GetPointer(), v->GetLength())) : std::string();
  };
  std::vector<std::string> files;
  for (gdcm::SequenceOfItems::SizeType i = 1; i <= records->GetNumberOfItems(); ++i) {
    const gdcm::DataSet& item = records->GetItem(i).GetNestedDataSet();
    if (value(item, kRecordType) != "IMAGE") continue;
    const std::string id = value(item, kFileId);
    if (id.empty()) throw Error(label + ": IMAGE record " + std::to_string(i) + " has no ReferencedFileID");
    fs::path file = dicomdir.parent_path();
    for (std::size_t at = 0;;) {
      const std::size_t end = std::min(id.find('\\', at), id.size());
      const std::string part = trim(id.substr(at, end - at));
      if (part.empty() || part == "." || part == ".." || part.find('/') != std::string::npos)
        throw Error(label + ": ReferencedFileID \"" + id + "\" would leave the DICOMDIR's folder");
      file /= part;
      if (end >= id.size()) break;
      at = end + 1;
    }
    std::error_code ec;
    if (!fs::is_regular_file(file, ec))
      throw Error(label + ": lists " + file.string() + " (ReferencedFileID \"" + id + "\"), which is missing");
    if (files.size() >= kMaxFiles) throw Error(label + ": more than " + std::to_string(kMaxFiles) + " images listed");
    files.push_back(file.string());
  }
  if (files.empty()) throw Error(label + ": lists no IMAGE record");
  return files;
}

// The files to scan: those a DICOMDIR lists (given itself, or found in the folder: a CD's
// images sit in subfolders beneath it), else every file of the folder.
std::vector<std::string> series_files(const fs::path& path, const std::string& label) {
  std::error_code ec;
  if (fs::is_regular_file(path, ec)) {
    if (!is_dicomdir_name(path)) throw Error(label + ": not a folder of slices or a DICOMDIR");
    return dicomdir_images(path);
  }
  if (!fs::is_directory(path, ec)) throw Error(label + ": not a folder (a DICOM series is a folder of slices)");
  std::vector<std::string> files;
  for (const auto& e : fs::directory_iterator(path, ec)) {
    if (!e.is_regular_file(ec)) continue;
    if (is_dicomdir_name(e.path())) return dicomdir_images(e.path());
    if (files.size() >= kMaxFiles)
      throw Error(label + ": more than " + std::to_string(kMaxFiles) + " files: not one series' folder");
    files.push_back(e.path().string());
  }
  if (ec) throw Error(label + ": cannot list: " + ec.message());
  return files;
}

Plan plan_series(const VolumeSpec& spec) {
  const std::string label = folder_label(spec.path);
  std::vector<std::string> files = series_files(spec.path, label);
  std::sort(files.begin(), files.end());

  gdcm::Scanner scanner;
  for (const gdcm::Tag& t : {kSeriesUid, kPosition, kOrientation, kPixelSpacing, kRows, kColumns, kFrames, kSamples,
                             kBitsAllocated, kBitsStored, kRepresentation, kIntercept, kSlope})
    scanner.AddTag(t);
  if (!files.empty() && !scanner.Scan(files)) throw Error(label + ": GDCM cannot scan the folder's files");

  // Images only: a DICOMDIR, a report or a stray file has no rows or no series.
  std::map<std::string, Series> by_uid;
  for (const std::string& f : files) {
    if (!scanner.IsKey(f.c_str())) continue;
    const char* uid = scanner.GetValue(f.c_str(), kSeriesUid);
    if (!uid || !scanner.GetValue(f.c_str(), kRows)) continue;
    Series& s = by_uid[trim(uid)];
    s.uid = trim(uid);
    s.slices.push_back({f});
  }
  if (by_uid.empty())
    throw Error(label + ": no DICOM image in the folder (" + std::to_string(files.size()) + " files)");
  const Series* chosen = nullptr;
  if (!spec.series.empty()) {
    auto it = by_uid.find(spec.series);
    if (it == by_uid.end()) {
      std::string list;
      for (const auto& [uid, s] : by_uid) list += (list.empty() ? "" : ", ") + uid;
      throw Error(label + ": no series " + spec.series + " (the folder has " + list + ")");
    }
    chosen = &it->second;
  } else if (by_uid.size() > 1) {
    std::string list;
    for (const auto& [uid, s] : by_uid)
      if (list.size() < 600)
        list += (list.empty() ? "" : ", ") + uid + " (" + std::to_string(s.slices.size()) + " slices)";
    throw Error(label + ": " + std::to_string(by_uid.size()) + " series in one folder: " + list +
                "; pick one with \"series\"");
  } else {
    chosen = &by_uid.begin()->second;
  }

  Plan plan;
  plan.slices = chosen->slices;
  const std::string first = plan.slices.front().file;
  const auto value = [&](const std::string& f, const gdcm::Tag& t) { return scanner.GetValue(f.c_str(), t); };
  const auto integer = [&](const std::string& f, const gdcm::Tag& t, long fallback) {
    const char* v = value(f, t);
    return v && *v ? std::strtol(v, nullptr, 10) : fallback;
  };
  const auto file_error = [&](const std::string& f, const std::string& problem) {
    return Error("file " + f + ": " + problem + " (series " + chosen->uid + " in " + label + ")");
  };
  const long rows = integer(first, kRows, 0), columns = integer(first, kColumns, 0);
  const auto orientation = numbers(value(first, kOrientation), 6);
  const auto spacing = numbers(value(first, kPixelSpacing), 2);
  if (!orientation) throw file_error(first, "no readable ImageOrientationPatient (0020,0037)");
  if (!spacing) throw file_error(first, "no readable PixelSpacing (0028,0030)");
  const glm::dvec3 row_dir((*orientation)[0], (*orientation)[1], (*orientation)[2]);
  const glm::dvec3 col_dir((*orientation)[3], (*orientation)[4], (*orientation)[5]);
  const glm::dvec3 normal(row_dir.y * col_dir.z - row_dir.z * col_dir.y, row_dir.z * col_dir.x - row_dir.x * col_dir.z,
                          row_dir.x * col_dir.y - row_dir.y * col_dir.x);
  plan.bits_allocated = unsigned(integer(first, kBitsAllocated, 0));
  const long bits_stored = integer(first, kBitsStored, long(plan.bits_allocated));
  plan.stored_signed = integer(first, kRepresentation, 0) == 1;

  for (Slice& s : plan.slices) {
    const std::string& f = s.file;
    if (integer(f, kFrames, 1) != 1) throw file_error(f, "multi-frame images are not supported");
    if (integer(f, kSamples, 1) != 1) throw file_error(f, "colour images (SamplesPerPixel > 1) are not volumes");
    if (integer(f, kRows, 0) != rows || integer(f, kColumns, 0) != columns)
      throw file_error(f, "is " + std::to_string(integer(f, kColumns, 0)) + "x" + std::to_string(integer(f, kRows, 0)) +
                              ", the series' first slice " + std::to_string(columns) + "x" + std::to_string(rows));
    if (unsigned(integer(f, kBitsAllocated, 0)) != plan.bits_allocated ||
        (integer(f, kRepresentation, 0) == 1) != plan.stored_signed)
      throw file_error(f, "stores its pixels in another type than the series' first slice");
    const auto o = numbers(value(f, kOrientation), 6);
    const auto ps = numbers(value(f, kPixelSpacing), 2);
    const auto p = numbers(value(f, kPosition), 3);
    if (!p) throw file_error(f, "no readable ImagePositionPatient (0020,0032)");
    if (!o || !ps) throw file_error(f, "no readable orientation or pixel spacing");
    for (int i = 0; i < 6; ++i)
      if (std::abs((*o)[i] - (*orientation)[i]) > 1e-4) throw file_error(f, "has another orientation than the series");
    for (int i = 0; i < 2; ++i)
      if (std::abs((*ps)[i] - (*spacing)[i]) > 1e-4 * std::abs((*spacing)[i]))
        throw file_error(f, "has another PixelSpacing than the series");
    s.position = glm::dvec3((*p)[0], (*p)[1], (*p)[2]);
    s.along = s.position.x * normal.x + s.position.y * normal.y + s.position.z * normal.z;
    if (const auto sl = numbers(value(f, kSlope), 1)) s.slope = (*sl)[0];
    if (const auto ic = numbers(value(f, kIntercept), 1)) s.intercept = (*ic)[0];
    if (s.slope == 0.0) throw file_error(f, "RescaleSlope is 0");
  }
  if (plan.bits_allocated != 8 && plan.bits_allocated != 16)
    throw file_error(first, "BitsAllocated " + std::to_string(plan.bits_allocated) + " is not supported (8 or 16)");
  std::sort(plan.slices.begin(), plan.slices.end(), [](const Slice& a, const Slice& b) { return a.along < b.along; });

  // Equal steps along the normal: a step longer than the shortest is a missing slice, one of
  // zero a doubled one.
  const std::size_t n = plan.slices.size();
  if (n < 2) throw Error(label + ": series " + chosen->uid + " has one slice: a volume needs at least 2 (contract §1)");
  double shortest = std::numeric_limits<double>::infinity();
  for (std::size_t k = 1; k < n; ++k) {
    const double step = plan.slices[k].along - plan.slices[k - 1].along;
    if (step < 1e-6)
      throw Error(label + ": series " + chosen->uid + ": " + plan.slices[k - 1].file + " and " + plan.slices[k].file +
                  " lie at the same position (a duplicate slice?)");
    shortest = std::min(shortest, step);
  }
  for (std::size_t k = 1; k < n; ++k) {
    const double step = plan.slices[k].along - plan.slices[k - 1].along;
    if (step - shortest > 0.01 * shortest)
      throw Error(label + ": series " + chosen->uid + ": uneven slice positions: " + plan.slices[k - 1].file + " and " +
                  plan.slices[k].file + " are " + std::to_string(step) + " apart, the closest slices " +
                  std::to_string(shortest) + " (a missing slice?)");
  }
  const double dz = (plan.slices.back().along - plan.slices.front().along) / double(n - 1);

  VolumeInfo& info = plan.info;
  info.dims = {columns, rows, std::int64_t(n)};
  info.spacing = {(*spacing)[1], (*spacing)[0], dz};  // PixelSpacing is (between rows, between columns)
  info.origin = plan.slices.front().position;
  bool same_rescale = true;
  for (const Slice& s : plan.slices)
    same_rescale = same_rescale && s.slope == plan.slices[0].slope && s.intercept == plan.slices[0].intercept;
  const double slope = plan.slices[0].slope, intercept = plan.slices[0].intercept;
  plan.rescaled = !(same_rescale && slope == 1.0 && intercept == 0.0);
  const int bits = int(std::clamp<long>(bits_stored, 1, long(plan.bits_allocated)));
  const double lo = plan.stored_signed ? -std::ldexp(1.0, bits - 1) : 0.0;
  const double hi = plan.stored_signed ? std::ldexp(1.0, bits - 1) - 1 : std::ldexp(1.0, bits) - 1;
  if (!plan.rescaled) {
    if (plan.bits_allocated == 8 && plan.stored_signed)
      info.type = VoxelType::Int16;  // int8 is no voxel type of contract §1: widened, exactly
    else
      info.type = plan.bits_allocated == 8 ? VoxelType::UInt8
                  : plan.stored_signed     ? VoxelType::Int16
                                           : VoxelType::UInt16;
  } else if (same_rescale && slope == 1.0 && intercept == std::floor(intercept) && lo + intercept >= -32768 &&
             hi + intercept <= 32767) {
    info.type = VoxelType::Int16;
  } else {
    info.type = VoxelType::Float32;
  }
  apply_overrides(info, spec);
  validate_info(info, label);
  if (std::int64_t(columns) * rows * std::int64_t(voxel_size(info.type)) > kMaxSliceBytes)
    throw Error(label + ": slices of " + std::to_string(columns) + "x" + std::to_string(rows) + " are more than " +
                std::to_string(kMaxSliceBytes >> 20) + " MiB each");
  if (grid_bytes(info.dims, info.type, label) > kMaxDecodedBytes)
    throw Error(label + ": " + dims_string(info.dims) + " " + std::string(to_string(info.type)) + " is more than " +
                std::to_string(kMaxDecodedBytes >> 30) + " GiB decoded");
  return plan;
}

// Clamped first: a value outside what BitsStored promised must not overflow the cast.
template <typename T>
void store_value(std::byte* out, double v) {
  if constexpr (std::is_integral_v<T>)
    v = std::clamp(v, double(std::numeric_limits<T>::lowest()), double(std::numeric_limits<T>::max()));
  const T t = static_cast<T>(v);
  std::memcpy(out, &t, sizeof t);
}

}  // namespace

bool is_dicomdir_name(const std::filesystem::path& p) {
  std::string name = p.filename().string();
  for (char& c : name) c = char(std::toupper(static_cast<unsigned char>(c)));
  return name == "DICOMDIR";
}

VolumeInfo read_dicom_volume_info(const VolumeSpec& spec) { return plan_series(spec).info; }

std::unique_ptr<VolumeSource> open_dicom_volume(const VolumeSpec& spec) {
  const Plan plan = plan_series(spec);
  const VolumeInfo& info = plan.info;
  const std::size_t slice_points = std::size_t(info.dims[0] * info.dims[1]);
  const std::size_t out_size = voxel_size(info.type);
  const std::size_t in_size = plan.bits_allocated / 8;
  // Grown slice by slice, once each slice's pixel data is there: headers alone never size the
  // volume's buffer (a folder of tiny files claiming huge slices fails on its first file).
  std::vector<std::byte> voxels;
  std::vector<char> pixels;
  for (std::size_t k = 0; k < plan.slices.size(); ++k) {
    const Slice& s = plan.slices[k];
    gdcm::ImageReader reader;
    reader.SetFileName(s.file.c_str());
    if (!reader.Read()) throw Error("file " + s.file + ": GDCM cannot read this DICOM image");
    const gdcm::Image& image = reader.GetImage();
    const gdcm::PixelFormat& pf = image.GetPixelFormat();
    if (image.GetDimension(0) != unsigned(info.dims[0]) || image.GetDimension(1) != unsigned(info.dims[1]) ||
        pf.GetBitsAllocated() != plan.bits_allocated || pf.GetSamplesPerPixel() != 1)
      throw Error("file " + s.file + ": its pixel data does not match its header (size, bits or samples)");
    // Native pixel data must hold the slice before a buffer is sized by the header.
    // Encapsulated (compressed) data is bounded by the slice cap of plan_series. (A file cut
    // inside its pixel data is padded by GDCM with a warning: not caught here.)
    if (!image.GetTransferSyntax().IsEncapsulated()) {
      const gdcm::ByteValue* value = image.GetDataElement().GetByteValue();
      const std::size_t have = value ? std::size_t(std::uint32_t(value->GetLength())) : 0;
      if (have < slice_points * in_size)
        throw Error("file " + s.file + ": pixel data of " + std::to_string(have) + " bytes, its header's " +
                    std::to_string(info.dims[0]) + "x" + std::to_string(info.dims[1]) + " slice needs " +
                    std::to_string(slice_points * in_size));
    }
    const std::size_t bytes = image.GetBufferLength();
    if (bytes != slice_points * in_size)
      throw Error("file " + s.file + ": pixel data of " + std::to_string(bytes) + " bytes, the slice needs " +
                  std::to_string(slice_points * in_size));
    pixels.resize(bytes);
    if (!image.GetBuffer(pixels.data())) throw Error("file " + s.file + ": GDCM cannot decode its pixel data");
    voxels.resize((k + 1) * slice_points * out_size);
    std::byte* out = voxels.data() + k * slice_points * out_size;
    // GDCM hands out the stored values in native byte order.
    for (std::size_t i = 0; i < slice_points; ++i) {
      double v = 0;
      if (in_size == 1) {
        v = plan.stored_signed ? double(static_cast<std::int8_t>(pixels[i]))
                               : double(static_cast<std::uint8_t>(pixels[i]));
      } else {
        std::uint16_t u;
        std::memcpy(&u, pixels.data() + 2 * i, 2);
        v = plan.stored_signed ? double(static_cast<std::int16_t>(u)) : double(u);
      }
      if (plan.rescaled) v = s.slope * v + s.intercept;
      switch (info.type) {
        case VoxelType::UInt8:
          store_value<std::uint8_t>(out + i * out_size, v);
          break;
        case VoxelType::UInt16:
          store_value<std::uint16_t>(out + i * out_size, v);
          break;
        case VoxelType::Int16:
          store_value<std::int16_t>(out + i * out_size, v);
          break;
        case VoxelType::Float32:
          store_value<float>(out + i * out_size, v);
          break;
      }
    }
  }
  return std::make_unique<MemoryVolumeSource>(info, std::move(voxels), spec.path.filename().string());
}

}  // namespace bc
