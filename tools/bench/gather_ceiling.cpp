// The ceiling of the CPU caster's AVX2 march (issue #15): the same 8-wide packets of rays through
// one 64-cell uint8 brick as ml256 (orthographic along -(1, 1, 1), pixels 0.88 voxels apart,
// step 0.5), doing only what every sample must: the position, the cell and its address, and the 8
// corners' four 32-bit gathers ("gather"), then also the weights and the trilinear value
// ("trilinear", with the loads the march uses); "scalar loads" fetches the same words with 32
// ordinary loads instead of the gathers. No transfer function, no compositing, no termination: what the march costs
// beyond these is the rest of its work. Prints M samples/s on 1 and on every hardware thread.
// Not a test: figures, not verdicts. Needs AVX2 (refuses to run without).
//   brickcast_gather_ceiling [--seconds S]
#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstring>
#include <string>
#include <thread>
#include <vector>

#include <immintrin.h>

namespace {

constexpr int kCells = 64, kPoints = kCells + 1;
constexpr double kStep = 0.5, kPixel = 450.0 / 512;

struct Packet {
  alignas(32) float g0[3][8], step[3][8];
  int steps = 0;
  std::int64_t samples = 0;  // in-brick samples of its lanes (the rest are steps a lane idles)
};

// The packets of every 8 x-adjacent pixels whose rays cross the brick.
std::vector<Packet> make_packets() {
  const double d[3] = {-1 / std::sqrt(3.0), -1 / std::sqrt(3.0), -1 / std::sqrt(3.0)};
  // contract §3 frame for up (0, 0, 1): right = normalize(d x up), up' = right x d.
  double right[3] = {d[1], -d[0], 0};
  const double rl = std::hypot(right[0], right[1]);
  for (double& r : right) r /= rl;
  const double up[3] = {right[1] * d[2] - right[2] * d[1], right[2] * d[0] - right[0] * d[2],
                        right[0] * d[1] - right[1] * d[0]};
  const double centre = kCells / 2.0, back = 200;
  std::vector<Packet> packets;
  const int half = int(std::ceil(kCells * 1.8 / kPixel / 2));
  for (int y = -half; y < half; ++y)
    for (int x0 = -half; x0 < half; x0 += 8) {
      Packet p{};
      for (int l = 0; l < 8; ++l) {
        const double u = (x0 + l + 0.5) * kPixel, v = (y + 0.5) * kPixel;
        double o[3];
        for (int a = 0; a < 3; ++a) o[a] = centre - back * d[a] + u * right[a] + v * up[a];
        double t0 = 0, t1 = 1e30;
        for (int a = 0; a < 3; ++a) {
          const double ta = (0 - o[a]) / d[a], tb = (kCells - o[a]) / d[a];
          t0 = std::max(t0, std::min(ta, tb));
          t1 = std::min(t1, std::max(ta, tb));
        }
        const std::int64_t first = std::int64_t(std::ceil(t0 / kStep)), last = std::int64_t(std::floor(t1 / kStep));
        const int n = t1 >= t0 ? int(std::max<std::int64_t>(0, last - first + 1)) : 0;
        for (int a = 0; a < 3; ++a) {
          p.g0[a][l] = float(o[a] + double(first) * kStep * d[a]);
          p.step[a][l] = float(kStep * d[a]);
        }
        p.steps = std::max(p.steps, n);
        p.samples += n;
      }
      if (p.steps > 0) packets.push_back(p);
    }
  return packets;
}

// The four 32-bit words of each lane's corner rows: hardware gathers, or (Scalar) 32 loads.
template <bool Scalar>
__attribute__((target("avx2"), always_inline)) inline void gather_rows(const int* p, __m256i base, __m256i nx,
                                                                       __m256i nxy, __m256i d[4]) {
  const __m256i two = _mm256_set1_epi32(2);
  const __m256i row[4] = {base, _mm256_sub_epi32(_mm256_add_epi32(base, nx), two),
                          _mm256_sub_epi32(_mm256_add_epi32(base, nxy), two),
                          _mm256_sub_epi32(_mm256_add_epi32(base, _mm256_add_epi32(nx, nxy)), two)};
  if constexpr (Scalar) {
    alignas(32) std::int32_t at[8];
    _mm256_store_si256(reinterpret_cast<__m256i*>(at), base);
    const auto* b = reinterpret_cast<const std::uint8_t*>(p);
    const std::int32_t off[4] = {0, kPoints - 2, kPoints * kPoints - 2, kPoints + kPoints * kPoints - 2};
    for (int r = 0; r < 4; ++r) {
      alignas(32) std::int32_t w[8];
      for (int l = 0; l < 8; ++l) std::memcpy(&w[l], b + at[l] + off[r], 4);
      d[r] = _mm256_load_si256(reinterpret_cast<const __m256i*>(w));
    }
  } else {
    for (int r = 0; r < 4; ++r) d[r] = _mm256_i32gather_epi32(p, row[r], 1);
  }
}

__attribute__((target("avx2"), always_inline)) inline __m256 lerp(__m256 a, __m256 b, __m256 t) {
  return _mm256_add_ps(a, _mm256_mul_ps(t, _mm256_sub_ps(b, a)));
}

__attribute__((target("avx2"), always_inline)) inline __m256 byte_at(__m256i d, int shift, __m256i bytes) {
  return _mm256_cvtepi32_ps(_mm256_and_si256(_mm256_srl_epi32(d, _mm_cvtsi32_si128(shift)), bytes));
}

template <bool Trilinear, bool Scalar>
__attribute__((target("avx2"))) std::uint32_t march(const std::vector<Packet>& packets, const std::uint8_t* data,
                                                    std::int64_t& lane_steps) {
  const __m256i nx = _mm256_set1_epi32(kPoints), nxy = _mm256_set1_epi32(kPoints * kPoints);
  const __m256 cell_lo = _mm256_setzero_ps(), cell_hi = _mm256_set1_ps(kCells - 1);
  const __m256i bytes = _mm256_set1_epi32(0xff);
  const int* p = reinterpret_cast<const int*>(data);
  __m256i acc_i = _mm256_setzero_si256();
  __m256 acc_f = _mm256_setzero_ps();
  for (const Packet& k : packets) {
    __m256 G0[3], S[3];
    for (int a = 0; a < 3; ++a) G0[a] = _mm256_load_ps(k.g0[a]), S[a] = _mm256_load_ps(k.step[a]);
    for (int j = 0; j < k.steps; ++j) {
      const __m256 fj = _mm256_set1_ps(float(j));
      __m256 w[3];
      __m256i c[3];
      for (int a = 0; a < 3; ++a) {
        const __m256 g = _mm256_add_ps(G0[a], _mm256_mul_ps(fj, S[a]));
        c[a] = _mm256_cvttps_epi32(_mm256_min_ps(_mm256_max_ps(g, cell_lo), cell_hi));
        if constexpr (Trilinear) w[a] = _mm256_sub_ps(g, _mm256_cvtepi32_ps(c[a]));
      }
      const __m256i base =
          _mm256_add_epi32(c[0], _mm256_add_epi32(_mm256_mullo_epi32(nx, c[1]), _mm256_mullo_epi32(nxy, c[2])));
      __m256i d[4];
      gather_rows<Scalar>(p, base, nx, nxy, d);
      const __m256i d0 = d[0], d1 = d[1], d2 = d[2], d3 = d[3];
      if constexpr (Trilinear) {
        const __m256 x00 = lerp(byte_at(d0, 0, bytes), byte_at(d0, 8, bytes), w[0]);
        const __m256 x10 = lerp(byte_at(d1, 16, bytes), byte_at(d1, 24, bytes), w[0]);
        const __m256 x01 = lerp(byte_at(d2, 16, bytes), byte_at(d2, 24, bytes), w[0]);
        const __m256 x11 = lerp(byte_at(d3, 16, bytes), byte_at(d3, 24, bytes), w[0]);
        acc_f = _mm256_add_ps(acc_f, lerp(lerp(x00, x10, w[1]), lerp(x01, x11, w[1]), w[2]));
      } else {
        acc_i = _mm256_add_epi32(acc_i, _mm256_xor_si256(_mm256_xor_si256(d0, d1), _mm256_xor_si256(d2, d3)));
      }
    }
    lane_steps += 8 * std::int64_t(k.steps);
  }
  alignas(32) std::uint32_t out[8];
  _mm256_store_si256(reinterpret_cast<__m256i*>(out), _mm256_add_epi32(acc_i, _mm256_castps_si256(acc_f)));
  std::uint32_t sum = 0;
  for (std::uint32_t v : out) sum ^= v;
  return sum;
}

}  // namespace

int main(int argc, char** argv) {
  double seconds = 1;
  for (int i = 1; i + 1 < argc; ++i)
    if (std::string(argv[i]) == "--seconds") seconds = std::stod(argv[i + 1]);
  __builtin_cpu_init();
  if (!__builtin_cpu_supports("avx2")) {
    std::fprintf(stderr, "gather_ceiling: this CPU has no AVX2\n");
    return 1;
  }
  std::vector<std::uint8_t> brick(std::size_t(kPoints) * kPoints * kPoints);
  for (std::size_t i = 0; i < brick.size(); ++i) brick[i] = std::uint8_t((i * 2654435761u) >> 24);
  const std::vector<Packet> packets = make_packets();
  std::int64_t samples = 0, steps = 0;
  for (const Packet& p : packets) samples += p.samples, steps += 8 * std::int64_t(p.steps);
  std::printf("%zu packets, %.2f M samples a pass, lanes busy %.1f %%\n", packets.size(), samples * 1e-6,
              100.0 * double(samples) / double(steps));
  const unsigned hw = std::max(1u, std::thread::hardware_concurrency());
  for (const int mode : {0, 1, 2})
    for (const unsigned threads : {1u, hw}) {
      const bool trilinear = mode == 2, scalar = mode == 1;
      std::atomic<std::int64_t> total{0};
      std::atomic<std::uint32_t> sink{0};
      const auto t0 = std::chrono::steady_clock::now();
      std::vector<std::thread> pool;
      for (unsigned t = 0; t < threads; ++t)
        pool.emplace_back([&] {
          std::int64_t lane_steps = 0;
          while (std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() < seconds)
            sink ^= trilinear ? march<true, true>(packets, brick.data(), lane_steps)
                    : scalar  ? march<false, true>(packets, brick.data(), lane_steps)
                              : march<false, false>(packets, brick.data(), lane_steps);
          total += lane_steps;
        });
      for (auto& t : pool) t.join();
      const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      std::printf("%-15s %u thread%s: %7.1f M lane-steps/s (%u)\n",
                  trilinear ? "trilinear"
                  : scalar  ? "scalar loads"
                            : "gather",
                  threads, threads == 1 ? " " : "s", double(total) / s * 1e-6, unsigned(sink.load() & 1));
    }
  return 0;
}
