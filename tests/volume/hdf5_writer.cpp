#include "hdf5_writer.h"

#include <hdf5.h>

#include <stdexcept>

namespace bc::test {
namespace {

hid_t file_type(VoxelType t, bool big) {
  switch (t) {
    case VoxelType::UInt8:
      return H5T_STD_U8LE;
    case VoxelType::UInt16:
      return big ? H5T_STD_U16BE : H5T_STD_U16LE;
    case VoxelType::Int16:
      return big ? H5T_STD_I16BE : H5T_STD_I16LE;
    case VoxelType::Float32:
      return big ? H5T_IEEE_F32BE : H5T_IEEE_F32LE;
  }
  return H5T_STD_U8LE;
}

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

void check(bool ok, const std::filesystem::path& path, const char* what) {
  if (!ok) throw std::runtime_error("write_h5: " + path.string() + ": " + what + " failed");
}

}  // namespace

void write_h5(const std::filesystem::path& path, const H5Write& w, std::span<const std::byte> voxels, bool append) {
  check(voxels.size() == std::size_t(w.dims[0] * w.dims[1] * w.dims[2]) * voxel_size(w.type), path, "the voxel count");
  const hid_t file = append ? H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT)
                            : H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  check(file >= 0, path, "opening");
  const hsize_t shape[3] = {hsize_t(w.dims[2]), hsize_t(w.dims[1]), hsize_t(w.dims[0])};
  const hid_t space = H5Screate_simple(3, shape, nullptr);
  const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
  if (w.chunk) {
    const hsize_t chunk[3] = {(*w.chunk)[0], (*w.chunk)[1], (*w.chunk)[2]};
    H5Pset_chunk(dcpl, 3, chunk);
  }
  if (w.gzip >= 0) H5Pset_deflate(dcpl, unsigned(w.gzip));
  const hid_t lcpl = H5Pcreate(H5P_LINK_CREATE);
  H5Pset_create_intermediate_group(lcpl, 1);
  const hid_t d = H5Dcreate2(file, w.name.c_str(), file_type(w.type, w.big_endian), space, lcpl, dcpl, H5P_DEFAULT);
  const bool written = d >= 0 && H5Dwrite(d, memory_type(w.type), H5S_ALL, H5S_ALL, H5P_DEFAULT, voxels.data()) >= 0;
  if (written && w.spacing_zyx) {
    const hsize_t three = 3;
    const hid_t aspace = H5Screate_simple(1, &three, nullptr);
    const hid_t a = H5Acreate2(d, w.spacing_name.c_str(), H5T_IEEE_F64LE, aspace, H5P_DEFAULT, H5P_DEFAULT);
    H5Awrite(a, H5T_NATIVE_DOUBLE, w.spacing_zyx->data());
    H5Aclose(a);
    H5Sclose(aspace);
  }
  if (d >= 0) H5Dclose(d);
  H5Pclose(lcpl);
  H5Pclose(dcpl);
  H5Sclose(space);
  H5Fclose(file);
  check(written, path, ("writing dataset " + w.name).c_str());
}

}  // namespace bc::test
