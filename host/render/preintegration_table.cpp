#include "host/render/preintegration_table.h"

#include <algorithm>
#include <string>
#include <thread>

#include "host/error.h"
#include "host/render/sampling.h"

namespace bc {

PreintegrationTable::PreintegrationTable(const TransferFunction& tf, double opacity_exponent, int n)
    : n_(n), exponent_(opacity_exponent) {
  if (n < 2 || n > 4096) throw Error("render.preintegration_table: must lie in [2, 4096], got " + std::to_string(n));
  constexpr int M = kSubSamples;
  rgba_.assign(std::size_t(n) * n * 4, 0.0);
  const double sub_exponent = opacity_exponent / M;
  // Entries (i, j) and (j, i) take the same sub-samples in opposite orders: the transfer
  // function and the opacity correction (the costly part) are evaluated once for both.
  auto build_rows = [&](int first, int stride) {
    std::array<std::array<double, 4>, M> sub;
    for (int i = first; i < n; i += stride) {
      const double s_i = double(i) / (n - 1);
      for (int j = i; j < n; ++j) {
        const double s_j = double(j) / (n - 1);
        for (int m = 0; m < M; ++m) {
          const double s = s_i + (s_j - s_i) * ((m + 0.5) / M);
          const auto c = tf.evaluate<double>(s);
          sub[m] = {c[0], c[1], c[2], sampling::corrected_alpha(c[3], sub_exponent)};
        }
        auto composite = [&](int from, int to, int step, double* out) {
          double C[3] = {0, 0, 0}, A = 0;
          for (int m = from; m != to; m += step) {
            const double w = (1 - A) * sub[m][3];
            for (int c = 0; c < 3; ++c) C[c] += w * sub[m][c];
            A += w;
          }
          out[0] = C[0], out[1] = C[1], out[2] = C[2], out[3] = A;
        };
        composite(0, M, 1, &rgba_[(std::size_t(i) * n + j) * 4]);
        if (j != i) composite(M - 1, -1, -1, &rgba_[(std::size_t(j) * n + i) * 4]);
      }
    }
  };
  // Rows interleaved over the cores: row i holds n - i pairs, so interleaving balances them.
  const int threads = int(std::clamp(std::thread::hardware_concurrency(), 1u, 16u));
  if (std::size_t(n) * n < 4096 || threads == 1) {
    build_rows(0, 1);
  } else {
    std::vector<std::jthread> pool;
    for (int t = 0; t < threads; ++t) pool.emplace_back(build_rows, t, threads);
  }
}

std::vector<float> PreintegrationTable::float_entries() const { return {rgba_.begin(), rgba_.end()}; }

std::array<double, 4> PreintegrationTable::lookup(double s_front, double s_back) const {
  int i0, j0;
  double wi, wj;
  table_cell(s_front, n_, i0, wi);
  table_cell(s_back, n_, j0, wj);
  const double *e00 = entry(i0, j0), *e01 = entry(i0, j0 + 1), *e10 = entry(i0 + 1, j0), *e11 = entry(i0 + 1, j0 + 1);
  std::array<double, 4> out;
  for (int c = 0; c < 4; ++c) {
    const double front0 = e00[c] + wj * (e01[c] - e00[c]);
    const double front1 = e10[c] + wj * (e11[c] - e10[c]);
    out[c] = front0 + wi * (front1 - front0);
  }
  return out;
}

}  // namespace bc
