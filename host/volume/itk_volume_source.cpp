// The only translation unit that includes ITK (it is slow to compile). ITK reads the headers
// (dims, spacing, origin, voxel type); for raw-encoded data we locate the voxel bytes ourselves
// and hand them to RawVolumeSource, which reads boxes straight from the file; compressed data
// is decoded once by ITK into memory, in the file's own type (contract §1).
#include "host/volume/itk_volume_source.h"

#include <algorithm>
#include <array>
#include <bit>
#include <cctype>
#include <cmath>
#include <cstring>
#include <fstream>
#include <optional>
#include <sstream>
#include <vector>

#include <itkImageIOBase.h>
#include <itkMetaImageIO.h>
#include <itkNiftiImageIO.h>
#include <itkNrrdImageIO.h>
#include <metaImage.h>

#include "host/error.h"
#include "host/volume/compressed_size.h"
#include "host/volume/memory_volume_source.h"
#include "host/volume/raw_volume_source.h"
#include "host/volume/volume_checks.h"

namespace bc {
namespace {

namespace fs = std::filesystem;
using IOComponent = itk::CommonEnums::IOComponent;

enum class Format { Nifti, NiftiGz, Nrrd, Meta };

std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

std::optional<Format> format_of(const fs::path& path) {
  const std::string name = lower(path.filename().string());
  if (ends_with(name, ".nii.gz")) return Format::NiftiGz;
  if (ends_with(name, ".nii")) return Format::Nifti;
  if (ends_with(name, ".nrrd") || ends_with(name, ".nhdr")) return Format::Nrrd;
  if (ends_with(name, ".mhd") || ends_with(name, ".mha")) return Format::Meta;
  return std::nullopt;
}

[[noreturn]] void fail(const fs::path& path, const std::string& problem) {
  throw Error("file " + path.string() + ": " + problem);
}

std::string component_name(IOComponent c) {
  switch (c) {
    case IOComponent::UCHAR:
      return "uint8";
    case IOComponent::CHAR:
      return "int8";
    case IOComponent::USHORT:
      return "uint16";
    case IOComponent::SHORT:
      return "int16";
    case IOComponent::UINT:
      return "uint32";
    case IOComponent::INT:
      return "int32";
    case IOComponent::ULONG:
    case IOComponent::ULONGLONG:
      return "uint64";
    case IOComponent::LONG:
    case IOComponent::LONGLONG:
      return "int64";
    case IOComponent::FLOAT:
      return "float32";
    case IOComponent::DOUBLE:
      return "float64";
    case IOComponent::LDOUBLE:
      return "long double";
    default:
      return "unknown";
  }
}

std::optional<VoxelType> voxel_type_of(IOComponent c) {
  switch (c) {
    case IOComponent::UCHAR:
      return VoxelType::UInt8;
    case IOComponent::USHORT:
      return VoxelType::UInt16;
    case IOComponent::SHORT:
      return VoxelType::Int16;
    case IOComponent::FLOAT:
      return VoxelType::Float32;
    default:
      return std::nullopt;
  }
}

std::int64_t size_of_file(const fs::path& p) {
  std::error_code ec;
  const auto n = fs::file_size(p, ec);
  return ec ? -1 : static_cast<std::int64_t>(n);
}

// The first `max` bytes of a file (headers are read by hand only to locate the voxel bytes).
std::string read_prefix(const fs::path& p, std::size_t max) {
  std::ifstream in(p, std::ios::binary);
  std::string s(max, '\0');
  in.read(s.data(), static_cast<std::streamsize>(max));
  s.resize(static_cast<std::size_t>(in.gcount()));
  return s;
}

std::string trim(const std::string& s) {
  const auto b = s.find_first_not_of(" \t\r");
  if (b == std::string::npos) return {};
  return s.substr(b, s.find_last_not_of(" \t\r") - b + 1);
}

// --- NIfTI-1: sizeof_hdr (348) gives the byte order; vox_offset where the voxels start.
struct NiftiHeader {
  bool swap = false;
  bool single_file = false;  // magic "n+1"
  std::int16_t datatype = 0;
  std::int16_t bitpix = 0;
  float vox_offset = 0, slope = 0, inter = 0;
};

std::optional<NiftiHeader> parse_nifti_header(const std::string& h) {
  if (h.size() < 348) return std::nullopt;
  NiftiHeader n;
  auto field = [&](std::size_t at, auto value) {
    std::memcpy(&value, h.data() + at, sizeof(value));
    if (n.swap) {
      auto* b = reinterpret_cast<std::byte*>(&value);
      std::reverse(b, b + sizeof(value));
    }
    return value;
  };
  if (field(0, std::int32_t{}) != 348) {
    n.swap = true;
    if (field(0, std::int32_t{}) != 348) return std::nullopt;
  }
  n.single_file = h.compare(344, 3, "n+1") == 0;
  n.datatype = field(70, std::int16_t{});
  n.bitpix = field(72, std::int16_t{});
  n.vox_offset = field(108, float{});
  n.slope = field(112, float{});
  n.inter = field(116, float{});
  if (!std::isfinite(n.vox_offset) || n.vox_offset < 348.0f || n.vox_offset > 1e12f) return std::nullopt;
  return n;
}

std::optional<RawLayout> nifti_layout(const fs::path& path, VoxelType type) {
  const auto n = parse_nifti_header(read_prefix(path, 352));
  if (!n || !n->single_file) return std::nullopt;  // anything unusual is left to ITK
  // ITK rescales (to float) when scl_slope is set and not the identity: let ITK decode those.
  if (n->slope != 0.0f && (n->slope != 1.0f || n->inter != 0.0f)) return std::nullopt;
  const std::int16_t expected = type == VoxelType::UInt8    ? 2
                                : type == VoxelType::Int16  ? 4
                                : type == VoxelType::UInt16 ? 512
                                                            : 16;
  if (n->datatype != expected) return std::nullopt;
  const bool big = (std::endian::native == std::endian::little) == n->swap;
  return RawLayout{path, static_cast<std::int64_t>(n->vox_offset), big ? std::endian::big : std::endian::little};
}

// ITK's NIfTI reader aborts the whole process (vnl's assert_finite, in an SVD of the
// orientation) on a non-finite or degenerate sform or qform: refuse those before ITK sees them.
void check_nifti_orientation(const fs::path& path, const std::string& h) {
  if (h.size() < 348) return;  // ITK refuses it itself
  bool swap = false;
  auto read = [&](std::size_t at, auto value) {
    std::memcpy(&value, h.data() + at, sizeof(value));
    if (swap) {
      auto* b = reinterpret_cast<std::byte*>(&value);
      std::reverse(b, b + sizeof(value));
    }
    return value;
  };
  // The byte order as nifti1_io decides it (need_nhdr_swap): by dim[0] when it is not 0, whatever
  // sizeof_hdr says, else by sizeof_hdr. Deciding by sizeof_hdr alone skipped these checks for a
  // header ITK then read.
  const auto in_range = [](std::int16_t d0) { return d0 >= 1 && d0 <= 7; };
  if (const std::int16_t d0 = read(40, std::int16_t{}); d0 != 0) {
    if (!in_range(d0)) {
      swap = true;
      if (!in_range(read(40, std::int16_t{}))) return;  // ITK refuses it
    }
  } else if (read(0, std::int32_t{}) != 348) {
    swap = true;
    if (read(0, std::int32_t{}) != 348) return;  // not NIfTI-1: ITK refuses it
  }
  auto finite = [&](const char* field, std::size_t at, int count) {
    for (int i = 0; i < count; ++i) {
      const float v = read(at + 4 * std::size_t(i), float{});
      if (!std::isfinite(v))
        fail(path, std::string("NIfTI header: ") + field + "[" + std::to_string(i) + "] is " + std::to_string(v) +
                       " (must be finite)");
    }
  };
  finite("pixdim", 76, 4);  // qfac and the spacings
  const auto qform_code = read(252, std::int16_t{}), sform_code = read(254, std::int16_t{});
  // nifti1_io uses the quaternion and the sform only when their code is > 0.
  if (qform_code > 0) {
    finite("quatern_b,c,d", 256, 3);
    finite("qoffset_x,y,z", 268, 3);
  }
  if (sform_code > 0) {
    finite("srow_x", 280, 4);
    finite("srow_y", 296, 4);
    finite("srow_z", 312, 4);
    for (int c = 0; c < 3; ++c) {
      double length2 = 0;
      for (int r = 0; r < 3; ++r) {
        const double v = read(280 + 16 * std::size_t(r) + 4 * std::size_t(c), float{});
        length2 += v * v;
      }
      if (!(length2 > 0))
        fail(path, "NIfTI header: sform (sform_code " + std::to_string(sform_code) + ") has a zero column " +
                       std::to_string(c) + " (srow_x/y/z[" + std::to_string(c) + "] all 0): no orientation");
    }
  }
}

// Compressed data must be decoded into memory: refuse it before decoding anything if it would
// not fit the limit.
void check_decode_limit(const fs::path& path, const VolumeInfo& info, std::int64_t voxel_bytes) {
  if (voxel_bytes > kMaxDecodedBytes)
    fail(path, "dims " + dims_string(info.dims) + " " + std::string(to_string(info.type)) + " would decode to " +
                   std::to_string(voxel_bytes) + " bytes, more than the " + std::to_string(kMaxDecodedBytes >> 30) +
                   " GiB limit for compressed volumes");
}

// Deflate expands at most 1032:1; the gzip and zlib wrappers only add bytes.
constexpr std::int64_t kMaxDeflateRatio = 1032;

// Before decompressing anything: the compressed bytes of `data` from `offset` on must be able to
// hold `expected` (a few bytes claiming gigabytes are refused at once, and a device such as
// /dev/zero, which has no size, is never read for ever).
void check_deflate_bound(const fs::path& path, const fs::path& data, std::int64_t offset, std::int64_t expected) {
  const std::int64_t stored = std::max<std::int64_t>(0, size_of_file(data) - offset);
  if (stored >= (expected + kMaxDeflateRatio - 1) / kMaxDeflateRatio) return;
  fail(path, "truncated data: expected " + std::to_string(expected) + " bytes, but " + std::to_string(stored) +
                 " compressed bytes" + (data == path ? std::string() : " in " + data.string()) +
                 " decompress to at most " + std::to_string(stored * kMaxDeflateRatio));
}

// The readers below us take some truncated gzip streams without complaint (the missing voxels
// come back as garbage): count the decompressed bytes of `data` from `offset` ourselves.
void check_gzip_length(const fs::path& path, const fs::path& data, std::int64_t offset, std::int64_t expected) {
  check_deflate_bound(path, data, offset, expected);
  bool intact = true;
  const std::int64_t found = gzip_decoded_size(data, offset, expected, intact);
  if (found < expected)
    fail(path, "truncated data: expected " + std::to_string(expected) + " bytes, found " + std::to_string(found) +
                   " (decompressed" + (intact ? ")" : ", the gzip stream ends early)"));
  if (!intact)
    fail(path, "truncated data: the gzip stream ends early or is corrupt after " + std::to_string(found) +
                   " decompressed bytes");
}

// The bytes a NIfTI file stores its voxels in: bitpix per voxel, which is not the decoded size
// when ITK rescales (scl_slope) to float32. A header ITK accepts but we cannot parse: a byte per
// voxel at least.
std::int64_t nifti_stored_bytes(const fs::path& path, const std::optional<NiftiHeader>& n, const VolumeInfo& info) {
  const std::int64_t per_voxel = n && n->bitpix >= 8 ? n->bitpix / 8 : 1;
  return checked_mul(info.point_count(), per_voxel, "file " + path.string());
}

// ITK's NIfTI reader takes a truncated .nii.gz without complaint: count the decompressed bytes.
void check_gzip_nifti_length(const fs::path& path, const VolumeInfo& info) {
  const auto n = parse_nifti_header(gzip_prefix(path, 352));
  const std::int64_t offset = n ? static_cast<std::int64_t>(n->vox_offset) : 0;
  check_gzip_length(path, path, 0, checked_add(offset, nifti_stored_bytes(path, n, info), "file " + path.string()));
}

// ITK's MetaImage reader also takes truncated compressed data without complaint.
void check_zlib_length(const fs::path& path, const VolumeInfo& info, const fs::path& data, std::int64_t offset,
                       std::int64_t voxel_bytes) {
  check_decode_limit(path, info, voxel_bytes);
  check_deflate_bound(path, data, offset, voxel_bytes);
  bool intact = true;
  const std::int64_t found = zlib_decoded_size(data, offset, voxel_bytes, intact);
  if (found < voxel_bytes)
    fail(path, "truncated data: expected " + std::to_string(voxel_bytes) + " bytes, found " + std::to_string(found) +
                   " (decompressed" + (intact ? ")" : ", the zlib stream ends early or is corrupt)"));
  if (!intact)
    fail(path, "truncated data: the zlib stream ends early or is corrupt after " + std::to_string(found) +
                   " decompressed bytes");
}

// --- NRRD: the header ends at the first empty line; we need encoding, data file, skips, endian.
struct NrrdHeader {
  std::int64_t header_bytes = 0;  // up to and including the empty line
  std::string encoding;
  std::string data_file;
  std::int64_t byte_skip = 0;
  std::int64_t line_skip = 0;
  std::string endian;
  bool complete = false;
};

// ITK's NrrdIO formats its errors with vsprintf into fixed buffers and copies header lines into
// them: a header line of control bytes or hundreds of characters overflows its heap (found by
// fuzz_volume_header: a `data file: LIST` entry of NULs). Such a header is refused before ITK
// sees it. Names and fields of real NRRD headers are printable and far shorter.
constexpr std::size_t kMaxNrrdLine = 255;
void check_nrrd_text(const fs::path& path) {
  const std::string text = read_prefix(path, 1 << 20);
  std::size_t line = 1, length = 0;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const auto c = static_cast<unsigned char>(text[i]);
    if (c == '\n') {
      if (length == 0 || (length == 1 && i > 0 && text[i - 1] == '\r')) return;  // the empty line: data follows
      ++line;
      length = 0;
      continue;
    }
    if (++length > kMaxNrrdLine)
      fail(path, "NRRD header line " + std::to_string(line) + " is longer than " + std::to_string(kMaxNrrdLine) +
                     " characters");
    if (c < 0x20 && c != '\t' && c != '\r')
      fail(path, "NRRD header line " + std::to_string(line) + " holds control byte " + std::to_string(int(c)));
  }
}

NrrdHeader parse_nrrd_header(const fs::path& path) {
  NrrdHeader h;
  const std::string text = read_prefix(path, 1 << 20);
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto eol = text.find('\n', pos);
    if (eol == std::string::npos) break;
    const std::string line = trim(text.substr(pos, eol - pos));
    pos = eol + 1;
    if (line.empty()) {
      h.complete = true;
      break;
    }
    if (line[0] == '#') continue;
    const auto colon = line.find(':');
    if (colon == std::string::npos) continue;
    std::string key = lower(trim(line.substr(0, colon)));
    key.erase(std::remove(key.begin(), key.end(), ' '), key.end());
    std::string value = line.substr(colon + 1);
    if (!value.empty() && value[0] == '=') continue;  // key:=value is a key/value pair, not a field
    value = trim(value);
    try {
      if (key == "encoding")
        h.encoding = lower(value);
      else if (key == "datafile")
        h.data_file = value;
      else if (key == "byteskip")
        h.byte_skip = std::stoll(value);
      else if (key == "lineskip")
        h.line_skip = std::stoll(value);
      else if (key == "endian")
        h.endian = lower(value);
    } catch (const std::exception&) {
      throw Error("file " + path.string() + ": bad NRRD field '" + line + "'");
    }
  }
  h.header_bytes = static_cast<std::int64_t>(pos);
  // A detached header (or one whose data is already at EOF) may end without an empty line.
  if (!h.complete && !h.data_file.empty()) h.complete = true;
  return h;
}

// A single detached data file (not "LIST" and not a multi-file format pattern "fmt min max").
std::optional<fs::path> nrrd_single_data_file(const fs::path& header, const NrrdHeader& h) {
  if (h.data_file.empty()) return header;
  if (h.data_file.rfind("LIST", 0) == 0 || h.data_file.find(' ') != std::string::npos) return std::nullopt;
  const fs::path p(h.data_file);
  return p.is_absolute() ? p : header.parent_path() / p;
}

// --- MetaImage: the data starts after the ElementDataFile line (LOCAL) or at HeaderSize.
std::optional<std::int64_t> meta_local_offset(const fs::path& path) {
  const std::string text = read_prefix(path, 1 << 20);
  const std::string lowered = lower(text);
  std::size_t at = 0;
  while ((at = lowered.find("elementdatafile", at)) != std::string::npos) {
    if (at == 0 || lowered[at - 1] == '\n') {
      const auto eol = text.find('\n', at);
      if (eol == std::string::npos) return std::nullopt;
      return static_cast<std::int64_t>(eol + 1);
    }
    ++at;
  }
  return std::nullopt;
}

// ITK's messages carry its own source location; the description alone is what users need.
std::string itk_message(const itk::ExceptionObject& e) {
  std::string d = e.GetDescription();
  if (d.empty()) d = e.what();
  // Drop "itk::ERROR: NrrdImageIO(0x55...): " — an object address means nothing to a user.
  if (d.rfind("itk::ERROR: ", 0) == 0) {
    const auto end = d.find("): ");
    if (end != std::string::npos) d = d.substr(end + 3);
  }
  while (!d.empty() && (d.back() == '\n' || d.back() == ' ')) d.pop_back();
  return d;
}

struct Header {
  VolumeInfo info;
  itk::ImageIOBase::Pointer io;
};

Header read_header(const fs::path& path, Format format) {
  Header h;
  switch (format) {
    case Format::Nifti:
    case Format::NiftiGz:
      h.io = itk::NiftiImageIO::New();
      break;
    case Format::Nrrd:
      h.io = itk::NrrdImageIO::New();
      break;
    case Format::Meta:
      h.io = itk::MetaImageIO::New();
      break;
  }
  const char* kind = format == Format::Nrrd ? "NRRD" : format == Format::Meta ? "MetaImage" : "NIfTI-1";
  if (format == Format::Nifti) check_nifti_orientation(path, read_prefix(path, 348));
  if (format == Format::NiftiGz) check_nifti_orientation(path, gzip_prefix(path, 348));
  if (format == Format::Nrrd) check_nrrd_text(path);
  try {
    if (!h.io->CanReadFile(path.c_str())) fail(path, std::string("not a readable ") + kind + " file");
    h.io->SetFileName(path.string());
    h.io->ReadImageInformation();
  } catch (const itk::ExceptionObject& e) {
    fail(path, std::string("cannot read ") + kind + " header: " + itk_message(e));
  }
  itk::ImageIOBase& io = *h.io;
  const unsigned n = io.GetNumberOfDimensions();
  if (n < 3)
    fail(path, std::to_string(n) + "-D image: a volume needs 3 axes of at least 2 points (a size-1 axis has no cells)");
  for (unsigned a = 3; a < n; ++a)
    if (io.GetDimensions(a) > 1)
      fail(path, std::to_string(n) + "-D image (axis " + std::to_string(a + 1) + " has " +
                     std::to_string(io.GetDimensions(a)) + " points): only 3-D volumes are supported");
  if (io.GetNumberOfComponents() != 1 || io.GetPixelType() != itk::CommonEnums::IOPixel::SCALAR)
    fail(path, "unsupported voxel type: " + std::string(itk::ImageIOBase::GetPixelTypeAsString(io.GetPixelType())) +
                   " with " + std::to_string(io.GetNumberOfComponents()) + " components of " +
                   component_name(io.GetComponentType()) + " (supported: scalar uint8, uint16, int16, float32)");
  const auto type = voxel_type_of(io.GetComponentType());
  if (!type)
    fail(path, "unsupported voxel type " + component_name(io.GetComponentType()) +
                   " (supported: uint8, uint16, int16, float32)");
  h.info.type = *type;
  for (unsigned a = 0; a < 3; ++a) {
    const auto d = io.GetDimensions(a);
    if (d > (std::uint64_t{1} << 40))
      fail(path, "dimension " + std::to_string(d) + " along axis " + std::to_string(a) + " is absurd");
    h.info.dims[a] = static_cast<std::int64_t>(d);
    h.info.spacing[a] = io.GetSpacing(a);
    h.info.origin[a] = io.GetOrigin(a);
  }
  return h;
}

// Where raw voxels lie, if the format and encoding allow reading them straight from a file.
std::optional<RawLayout> raw_layout(const fs::path& path, Format format, Header& h, std::int64_t voxel_bytes) {
  switch (format) {
    case Format::NiftiGz:
      return std::nullopt;
    case Format::Nifti:
      return nifti_layout(path, h.info.type);
    case Format::Nrrd: {
      const NrrdHeader nh = parse_nrrd_header(path);
      const auto data = nrrd_single_data_file(path, nh);
      const std::int64_t base = *data == path ? nh.header_bytes : 0;
      if ((nh.encoding == "gzip" || nh.encoding == "gz") && data && nh.complete) {
        // byte skip counts decompressed bytes here.
        check_decode_limit(path, h.info, voxel_bytes);
        check_gzip_length(path, *data, base,
                          checked_add(std::max<std::int64_t>(0, nh.byte_skip), voxel_bytes, "file " + path.string()));
      }
      if (nh.encoding != "raw" || !data || nh.line_skip != 0 || !nh.complete) return std::nullopt;
      const std::endian endian = nh.endian == "big"      ? std::endian::big
                                 : nh.endian == "little" ? std::endian::little
                                                         : std::endian::native;
      std::int64_t offset = base + nh.byte_skip;
      if (nh.byte_skip == -1)
        offset = std::max<std::int64_t>(base, size_of_file(*data) - voxel_bytes);
      else if (nh.byte_skip < 0)
        fail(path, "bad byte skip " + std::to_string(nh.byte_skip));
      return RawLayout{*data, offset, endian};
    }
    case Format::Meta: {
      auto* meta = static_cast<itk::MetaImageIO&>(*h.io).GetMetaImagePointer();
      const std::string element_file = meta->ElementDataFileName();
      const std::endian endian = meta->BinaryDataByteOrderMSB() ? std::endian::big : std::endian::little;
      if (lower(element_file) == "local") {
        const auto offset = meta_local_offset(path);
        if (meta->CompressedData() && offset) check_zlib_length(path, h.info, path, *offset, voxel_bytes);
        if (meta->CompressedData() || meta->HeaderSize() != 0 || !offset) return std::nullopt;
        return RawLayout{path, *offset, endian};
      }
      if (element_file.rfind("LIST", 0) == 0 || element_file.find('%') != std::string::npos) return std::nullopt;
      fs::path data(element_file);
      if (!data.is_absolute()) data = path.parent_path() / data;
      if (!fs::exists(data)) fail(path, "detached data file " + data.string() + " is missing");
      if (meta->CompressedData()) {
        check_zlib_length(path, h.info, data, std::max(0, meta->HeaderSize()), voxel_bytes);
        return std::nullopt;
      }
      std::int64_t offset = meta->HeaderSize();
      if (offset == -1)
        offset = std::max<std::int64_t>(0, size_of_file(data) - voxel_bytes);
      else if (offset < 0)
        fail(path, "bad HeaderSize " + std::to_string(offset));
      return RawLayout{data, offset, endian};
    }
  }
  return std::nullopt;
}

// --- What ITK decodes into memory (compressed, text or multi-file data) gets a buffer of the
// header's size: refuse a header whose voxels could not come from the bytes there are, before
// that buffer is allocated (a few bytes claiming 2000^3 voxels must not cost 8 GB).

// More files than any volume has slices: a pattern beyond it is refused rather than stat'ed.
constexpr std::int64_t kMaxDataFiles = std::int64_t{1} << 16;

// The least encoded bytes that can hold `voxel_bytes` in a NRRD encoding (or MetaImage's
// "raw"/"zlib"); 0 where nothing can be said.
std::int64_t min_encoded_bytes(const std::string& encoding, std::int64_t voxel_bytes, VoxelType type,
                               const fs::path& path) {
  if (encoding == "raw") return voxel_bytes;
  if (encoding == "hex") return checked_mul(voxel_bytes, 2, "file " + path.string());
  if (encoding == "ascii" || encoding == "text" || encoding == "txt")
    return voxel_bytes / static_cast<std::int64_t>(voxel_size(type));  // a character per value at least
  if (encoding == "gzip" || encoding == "gz" || encoding == "zlib")
    return (voxel_bytes + kMaxDeflateRatio - 1) / kMaxDeflateRatio;
  return 0;
}

std::int64_t existing_file_size(const fs::path& header, const fs::path& data) {
  const std::int64_t n = size_of_file(data);
  if (n < 0) fail(header, "data file " + data.string() + " is missing");
  return n;
}

// The total size of the files a multi-file data set names: "LIST" then one name per line after
// the line of `key_line_at`, or a pattern "FORMAT MIN MAX [STEP ...]" with one %d-style
// conversion. nullopt when the value is neither (ITK refuses those itself).
std::optional<std::int64_t> multi_file_bytes(const fs::path& header, const std::string& value, const std::string& text,
                                             std::size_t key_line_at) {
  const fs::path dir = header.parent_path();
  auto resolve = [&](const std::string& name) { return fs::path(name).is_absolute() ? fs::path(name) : dir / name; };
  std::int64_t total = 0;
  if (value.rfind("LIST", 0) == 0) {
    std::size_t pos = text.find('\n', key_line_at);
    std::int64_t files = 0;
    while (pos != std::string::npos && pos + 1 < text.size()) {
      const auto eol = text.find('\n', pos + 1);
      const std::string name = trim(text.substr(pos + 1, eol == std::string::npos ? std::string::npos : eol - pos - 1));
      pos = eol;
      if (name.empty()) continue;
      if (++files > kMaxDataFiles)
        fail(header, "more than " + std::to_string(kMaxDataFiles) + " data files in its LIST");
      total += existing_file_size(header, resolve(name));
    }
    return total;
  }
  std::istringstream in(value);
  std::string format;
  long long first = 0, last = 0, step = 1;
  if (!(in >> format >> first >> last)) return std::nullopt;
  if (!(in >> step)) step = 1;
  const auto pct = format.find('%');
  if (pct == std::string::npos || format.find('%', pct + 1) != std::string::npos) return std::nullopt;
  std::size_t conv = pct + 1;
  while (conv < format.size() && std::isdigit(static_cast<unsigned char>(format[conv]))) ++conv;
  if (conv >= format.size() || (format[conv] != 'd' && format[conv] != 'i' && format[conv] != 'u') || conv - pct > 3)
    return std::nullopt;
  if (step == 0 || (last - first) / step < 0) return std::nullopt;
  if ((last - first) / step >= kMaxDataFiles)
    fail(header, "data file pattern '" + value + "' names more than " + std::to_string(kMaxDataFiles) + " files");
  const int width = conv > pct + 1 ? std::stoi(format.substr(pct + 1, conv - pct - 1)) : 0;
  const bool zero_pad = conv > pct + 1 && format[pct + 1] == '0';
  for (long long i = first; step > 0 ? i <= last : i >= last; i += step) {
    std::string number = std::to_string(i);
    if (static_cast<int>(number.size()) < width)
      number.insert(0, std::size_t(width) - number.size(), zero_pad ? '0' : ' ');
    total += existing_file_size(header, resolve(format.substr(0, pct) + number + format.substr(conv + 1)));
  }
  return total;
}

// Where the value of a header line `key` (lowercased, spaces removed) starts its line.
std::size_t key_line(const std::string& text, const std::string& key, char separator) {
  std::size_t pos = 0;
  while (pos < text.size()) {
    const auto eol = text.find('\n', pos);
    const std::string line = text.substr(pos, eol == std::string::npos ? std::string::npos : eol - pos);
    const auto sep = line.find(separator);
    if (sep != std::string::npos) {
      std::string k = lower(trim(line.substr(0, sep)));
      k.erase(std::remove(k.begin(), k.end(), ' '), k.end());
      if (k == key) return pos;
    }
    if (eol == std::string::npos) break;
    pos = eol + 1;
  }
  return std::string::npos;
}

void check_source_bytes(const fs::path& path, Format format, Header& h, std::int64_t voxel_bytes) {
  std::string encoding = "raw";
  std::optional<std::int64_t> have;
  std::string where = "the file";
  switch (format) {
    case Format::NiftiGz:
      return;  // counted exactly (check_gzip_nifti_length)
    case Format::Nifti: {
      const auto n = parse_nifti_header(read_prefix(path, 352));
      const std::int64_t offset = n ? static_cast<std::int64_t>(n->vox_offset) : 348;
      const std::int64_t stored = nifti_stored_bytes(path, n, h.info), found = size_of_file(path) - offset;
      if (found < stored)
        fail(path, "truncated data: dims " + dims_string(h.info.dims) + " need " + std::to_string(stored) +
                       " bytes of voxels (bitpix " + std::to_string(n ? n->bitpix : 8) + "), the file has " +
                       std::to_string(std::max<std::int64_t>(0, found)) + " after its " + std::to_string(offset) +
                       "-byte header");
      return;
    }
    case Format::Nrrd: {
      const NrrdHeader nh = parse_nrrd_header(path);
      encoding = nh.encoding;
      // ITK's NrrdIO is built without bzip2 (it would fail after our allocation), and bzip2's
      // expansion has no useful bound.
      if (encoding == "bzip2" || encoding == "bz2")
        fail(path, "encoding " + encoding + ": bzip2-encoded NRRD data is not supported");
      if (const auto data = nrrd_single_data_file(path, nh)) {
        have = existing_file_size(path, *data) - (*data == path ? nh.header_bytes : 0);
        if (*data != path) where = "data file " + data->string();
      } else {
        const std::string text = read_prefix(path, 1 << 20);
        have = multi_file_bytes(path, nh.data_file, text, key_line(text, "datafile", ':'));
        where = "the data files";
      }
      break;
    }
    case Format::Meta: {
      auto* meta = static_cast<itk::MetaImageIO&>(*h.io).GetMetaImagePointer();
      const std::string element_file = meta->ElementDataFileName();
      if (meta->CompressedData()) encoding = "zlib";
      if (lower(element_file) == "local") {
        have = size_of_file(path) - meta_local_offset(path).value_or(0);
      } else if (element_file.rfind("LIST", 0) == 0 || element_file.find('%') != std::string::npos) {
        const std::string text = read_prefix(path, 1 << 20);
        have = multi_file_bytes(path, element_file, text, key_line(text, "elementdatafile", '='));
        where = "the data files";
      } else {
        const fs::path data =
            fs::path(element_file).is_absolute() ? fs::path(element_file) : path.parent_path() / element_file;
        have = existing_file_size(path, data);
        where = "data file " + data.string();
      }
      break;
    }
  }
  const std::int64_t need = min_encoded_bytes(encoding, voxel_bytes, h.info.type, path);
  if (have && *have < need)
    fail(path, "truncated data: dims " + dims_string(h.info.dims) + " " + std::string(to_string(h.info.type)) +
                   " need " + std::to_string(voxel_bytes) + " bytes of voxels, which " + encoding + " data of " +
                   std::to_string(std::max<std::int64_t>(0, *have)) + " bytes (" + where + ") cannot hold");
}

std::unique_ptr<VolumeSource> decode_into_memory(const fs::path& path, Format format, Header& h,
                                                 std::int64_t voxel_bytes) {
  check_decode_limit(path, h.info, voxel_bytes);
  check_source_bytes(path, format, h, voxel_bytes);
  if (format == Format::NiftiGz) check_gzip_nifti_length(path, h.info);
  std::vector<std::byte> voxels(static_cast<std::size_t>(voxel_bytes));
  try {
    itk::ImageIORegion region(h.io->GetNumberOfDimensions());
    for (unsigned a = 0; a < h.io->GetNumberOfDimensions(); ++a) {
      region.SetIndex(a, 0);
      region.SetSize(a, h.io->GetDimensions(a));
    }
    h.io->SetIORegion(region);
    h.io->Read(voxels.data());
  } catch (const itk::ExceptionObject& e) {
    fail(path, "truncated or corrupt data: expected " + std::to_string(voxel_bytes) + " bytes of voxels (" +
                   dims_string(h.info.dims) + " " + std::string(to_string(h.info.type)) + "): " + itk_message(e));
  }
  return std::make_unique<MemoryVolumeSource>(h.info, std::move(voxels), path.filename().string());
}

// The file's format by its extension; any other extension is an error naming it.
std::optional<Format> known_format(const fs::path& path) {
  const auto format = format_of(path);
  if (!format)
    fail(path,
         "unknown extension '" + path.extension().string() + "' (expected .nii, .nii.gz, .nrrd, .nhdr, .mhd or .mha)");
  return format;
}

}  // namespace

VolumeInfo read_file_volume_info(const VolumeSpec& spec) {
  const fs::path& path = spec.path;
  const auto format = known_format(path);
  Header h = read_header(path, *format);
  apply_overrides(h.info, spec);
  validate_info(h.info, "file " + path.string());
  return h.info;
}

std::unique_ptr<VolumeSource> open_file_volume(const VolumeSpec& spec) {
  const fs::path& path = spec.path;
  const auto format = known_format(path);
  // NrrdIO fails on a missing detached file with a vague message: name it ourselves first.
  if (*format == Format::Nrrd) {
    const NrrdHeader nh = parse_nrrd_header(path);
    const auto data = nrrd_single_data_file(path, nh);
    if (data && *data != path && !fs::exists(*data)) fail(path, "detached data file " + data->string() + " is missing");
  }
  Header h = read_header(path, *format);
  apply_overrides(h.info, spec);
  validate_info(h.info, "file " + path.string());
  const std::int64_t voxel_bytes = grid_bytes(h.info.dims, h.info.type, "file " + path.string());
  if (auto layout = raw_layout(path, *format, h, voxel_bytes))
    return std::make_unique<RawVolumeSource>(h.info, *layout, path);
  return decode_into_memory(path, *format, h, voxel_bytes);
}

FileHeaderFacts read_file_header_facts(const VolumeSpec& spec) {
  const fs::path& path = spec.path;
  const auto format = known_format(path);
  Header h = read_header(path, *format);
  FileHeaderFacts f;
  f.format = *format == Format::Nrrd ? "NRRD" : *format == Format::Meta ? "MetaImage" : "NIfTI-1";
  switch (h.io->GetByteOrder()) {
    case itk::CommonEnums::IOByteOrder::BigEndian:
      f.byte_order = "big";
      break;
    case itk::CommonEnums::IOByteOrder::LittleEndian:
      f.byte_order = "little";
      break;
    default:
      f.byte_order = "not applicable";
  }
  if (voxel_size(h.info.type) == 1) f.byte_order = "not applicable";
  const std::int64_t voxel_bytes = grid_bytes(h.info.dims, h.info.type, "file " + path.string());
  f.encoding = raw_layout(path, *format, h, voxel_bytes) ? "raw (read in place)" : "compressed (decoded whole)";
  for (unsigned a = 0; a < 3; ++a) {
    const std::vector<double> d = h.io->GetDirection(a);
    int best = 0;
    for (int k = 0; k < 3; ++k) {
      f.direction[a][k] = k < int(d.size()) ? d[k] : 0.0;
      if (std::abs(f.direction[a][k]) > std::abs(f.direction[a][best])) best = k;
    }
    const char* letters[3][2] = {{"L", "R"}, {"P", "A"}, {"S", "I"}};
    f.orientation += letters[best][f.direction[a][best] < 0 ? 1 : 0];
  }
  return f;
}

}  // namespace bc
