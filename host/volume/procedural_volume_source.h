#pragma once
// A volume computed on demand from a field f(x, y, z) in [0, 1] on [-1, 1]^3 (contract §9): any box
// of any size is generated when asked, with no memory beyond the box itself.
#include <string>

#include "host/volume/volume_source.h"

namespace bc {

// A field over [-1, 1]^3 with values in [0, 1], in double precision.
using UnitField = double (*)(double x, double y, double z);

// The two fields a scene names (contract §9).
// Marschner–Lobb: f(x, y, z) = (1 - sin(pi z / 2) + 0.25 (1 + cos(2 pi 6 cos(pi r / 2)))) / 2.5,
// r = sqrt(x^2 + y^2); in [0, 1] on [-1, 1]^3.
double marschner_lobb(double x, double y, double z);
// The 3D Shepp–Logan head phantom: Kak & Slaney's ten ellipsoids with the modified,
// higher-contrast intensities (Toft) as tabulated in M. Schabel's phantom3d. The sum of the
// intensities of the ellipsoids holding (x, y, z), clamped to [0, 1]: 1 in the skull, 0.2 in the
// brain, 0 outside the head.
double shepp_logan(double x, double y, double z);

// How contract §9 stores f in [0, 1]: round(255 f), round(65535 f), round(32767 f) for int16, f as
// float32 (f is clamped to [0, 1] first so rounding noise cannot wrap).
void store_unit_value(double f, VoxelType type, std::byte* dst);

// contract §1: the stored range of f in [0, 1] for `type`.
ValueRange unit_value_range(VoxelType type);

class ProceduralVolumeSource final : public VolumeSource {
 public:
  ProceduralVolumeSource(const VolumeInfo& info, std::string name, UnitField field);

  const VolumeInfo& info() const override { return info_; }
  void read(const GridBox& box, std::span<std::byte> dst) const override;
  ValueRange default_window() const override { return unit_value_range(info_.type); }
  std::string describe() const override;

 private:
  VolumeInfo info_;
  std::string name_;
  UnitField field_;
};

}  // namespace bc
