#pragma once
// The Marschner–Lobb test signal exactly as contract §9 defines it.
namespace bc {

// f(x, y, z) = (1 - sin(pi z / 2) + 0.25 (1 + cos(2 pi 6 cos(pi r / 2)))) / 2.5, r = sqrt(x^2 + y^2);
// in [0, 1] on [-1, 1]^3.
double marschner_lobb(double x, double y, double z);

}  // namespace bc
