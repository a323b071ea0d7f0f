#pragma once
// HDF5 datasets through libhdf5 (the scene's {"hdf5": FILE, "dataset": "/path"}): a 3-D dataset
// of uint8, uint16, int16 or float32 (any byte order), contiguous or chunked (gzip and the other
// filters libhdf5 has built in), read box by box as hyperslabs, so only the chunks a box touches
// are read and decoded. HDF5's C order [z][y][x] (numpy's, h5py's) is our x fastest: the
// dataset's last axis is x. libhdf5 stays inside hdf5_volume_source.cpp.
#include <memory>

#include "host/volume/volume_source.h"
#include "host/volume/volume_spec.h"

namespace bc {

// Opens spec.path's spec.dataset (spec.kind == Hdf5; with no dataset, the file's only 3-D
// dataset). Throws bc::Error naming the file, the dataset and the problem.
std::unique_ptr<VolumeSource> open_hdf5_volume(const VolumeSpec& spec);

}  // namespace bc
