#pragma once
// contract §11: the pre-integrated transfer function. Entry (i, j) is the premultiplied colour and
// opacity of a segment of thickness dt whose scalar runs linearly from s_f = i/(N-1) to
// s_b = j/(N-1): the front-to-back composite (§4) of M = 64 sub-samples at
// s = s_f + (s_b - s_f)(m + 0.5)/M, each with the §2 opacity of thickness dt/M. Built in double
// once per frame; it is the one source of truth for every renderer (the GPU gets a float copy).
#include <array>
#include <cmath>
#include <cstddef>
#include <vector>

#include "host/scene/transfer_function.h"

namespace bc {

// What a table is built from (contract §11): renderers keep theirs while these stay the same.
struct PreintegrationInputs {
  std::vector<TfPoint> points;
  double opacity_exponent = 0;  // dt / d_ref
  int n = 0;
  bool operator==(const PreintegrationInputs&) const = default;
};

class PreintegrationTable {
 public:
  static constexpr int kSubSamples = 64;  // M

  // `opacity_exponent` = dt / d_ref (FrameSetup::opacity_exponent); n = N in [2, 4096].
  PreintegrationTable(const TransferFunction& tf, double opacity_exponent, int n);

  int size() const { return n_; }
  double opacity_exponent() const { return exponent_; }

  // Premultiplied (r, g, b, a) of entry (i, j): front index i, back index j.
  const double* entry(int i, int j) const { return &rgba_[(std::size_t(i) * n_ + std::size_t(j)) * 4]; }

  // Every entry, (r, g, b, a) each, front index major: element 4 (i N + j) + c. The float
  // copies of the CPU caster and the GPU are this, rounded.
  const std::vector<double>& entries() const { return rgba_; }
  std::vector<float> float_entries() const;

  // Bilinear lookup at (s_f (N-1), s_b (N-1)) (contract §11); s_f and s_b in [0, 1].
  std::array<double, 4> lookup(double s_front, double s_back) const;

 private:
  int n_;
  double exponent_;
  std::vector<double> rgba_;
};

// The bilinear cell and weights of a scalar in [0, 1] on an N-node axis: node i0 and i0 + 1
// with weight w on the latter. Shared by every C++ lookup so they interpolate alike.
template <typename Real>
inline void table_cell(Real s, int n, int& i0, Real& w) {
  const Real x = s * Real(n - 1);
  i0 = static_cast<int>(x);  // s >= 0: truncation is floor
  if (i0 > n - 2) i0 = n - 2;
  if (i0 < 0) i0 = 0;
  w = x - Real(i0);
}

}  // namespace bc
