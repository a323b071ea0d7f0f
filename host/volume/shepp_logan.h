#pragma once
// The 3D Shepp–Logan head phantom (contract §9): Kak & Slaney's ten ellipsoids with the modified,
// higher-contrast intensities (Toft) as tabulated in M. Schabel's phantom3d.
namespace bc {

// Sum of the intensities of the ellipsoids holding (x, y, z) on [-1, 1]^3, clamped to [0, 1]:
// 1 in the skull, 0.2 in the brain, 0 outside the head.
double shepp_logan(double x, double y, double z);

}  // namespace bc
