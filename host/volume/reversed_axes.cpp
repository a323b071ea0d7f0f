#include "host/volume/reversed_axes.h"

#include <cstring>
#include <utility>
#include <vector>

#include "host/volume/volume_checks.h"
#include "host/volume/volume_spec.h"

namespace bc {
namespace {

class ReversedAxesSource final : public VolumeSource {
 public:
  ReversedAxesSource(std::unique_ptr<VolumeSource> inner, const VolumeSpec& spec)
      : inner_(std::move(inner)), info_(inner_->info()) {
    std::swap(info_.dims[0], info_.dims[2]);
    std::swap(info_.spacing.x, info_.spacing.z);
    std::swap(info_.origin.x, info_.origin.z);
    apply_overrides(info_, spec);
  }

  const VolumeInfo& info() const override { return info_; }

  void read(const GridBox& box, std::span<std::byte> dst) const override {
    const GridBox in{{box.lo[2], box.lo[1], box.lo[0]}, {box.hi[2], box.hi[1], box.hi[0]}};
    const std::size_t vs = voxel_size(info_.type);
    std::vector<std::byte> buf(std::size_t(in.count()) * vs);
    inner_->read(in, buf);
    // buf is x-fastest in inner's axes, i.e. ours reversed: buf[z + nz (y + ny x)].
    const std::int64_t nx = box.extent(0), ny = box.extent(1), nz = box.extent(2);
    for (std::int64_t z = 0; z < nz; ++z)
      for (std::int64_t y = 0; y < ny; ++y)
        for (std::int64_t x = 0; x < nx; ++x)
          std::memcpy(dst.data() + std::size_t(x + nx * (y + ny * z)) * vs,
                      buf.data() + std::size_t(z + nz * (y + ny * x)) * vs, vs);
  }

  ValueRange default_window() const override { return inner_->default_window(); }
  std::string describe() const override { return inner_->describe() + " (axes xyz)"; }

 private:
  std::unique_ptr<VolumeSource> inner_;
  VolumeInfo info_;
};

}  // namespace

std::unique_ptr<VolumeSource> reverse_axes(std::unique_ptr<VolumeSource> inner, const VolumeSpec& spec) {
  return std::make_unique<ReversedAxesSource>(std::move(inner), spec);
}

}  // namespace bc
