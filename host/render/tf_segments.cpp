#include "host/render/tf_segments.h"

#include <array>

namespace bc {

std::vector<TfSegment> tf_segments(const TransferFunction& tf) {
  const auto& points = tf.points();
  const std::size_t n = points.size();
  std::vector<float> s;
  std::vector<std::array<float, 4>> v;
  for (const TfPoint& p : points) {
    s.push_back(float(p.s));
    v.push_back({float(p.r), float(p.g), float(p.b), float(p.a)});
  }
  std::vector<TfSegment> segments(n + 1);
  for (std::size_t m = 0; m <= n && n > 0; ++m) {
    const std::size_t i = m == 0 ? 0 : m - 1;
    TfSegment& g = segments[m];
    g.s0 = m == 0 ? 0.0f : s[i];
    for (int c = 0; c < 4; ++c) {
      g.value[c] = v[i][c];
      if (m > 0 && m < n && s[m] > s[i]) g.slope[c] = (v[m][c] - v[i][c]) / (s[m] - s[i]);
    }
  }
  return segments;
}

}  // namespace bc
