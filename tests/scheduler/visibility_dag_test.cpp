// Property tests of the contract §6 front-neighbour DAG against a geometric ray walk in brick
// units: along every ray, each brick it enters through a face must have the brick it came
// from as its front neighbour on that axis, and no brick may come after one of its own
// back-descendants. Also: the DAG is acyclic and the levels are longest chains.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "scheduler/visibility_dag.h"

namespace bc::sched {
namespace {

using Vec = std::array<double, 3>;

// The bricks a ray meets for t > 0, in order, with the axis crossed to enter each (-1 first).
std::vector<std::pair<BrickId, int>> walk(const GridShape& g, Vec o, Vec d) {
  std::vector<std::pair<BrickId, int>> out;
  double t0 = 0, t1 = INFINITY;
  for (int a = 0; a < 3; ++a) {
    if (d[a] == 0) {
      if (o[a] <= 0 || o[a] >= g.counts[a]) return out;
      continue;
    }
    double ta = (0 - o[a]) / d[a], tb = (g.counts[a] - o[a]) / d[a];
    if (ta > tb) std::swap(ta, tb);
    t0 = std::max(t0, ta);
    t1 = std::min(t1, tb);
  }
  if (!(t0 < t1)) return out;
  const double tm = t0 + 1e-9 * (t1 - t0);
  std::array<int, 3> c;
  Vec next, delta;
  std::array<int, 3> step;
  for (int a = 0; a < 3; ++a) {
    const double p = o[a] + tm * d[a];
    c[a] = std::clamp(static_cast<int>(std::floor(p)), 0, g.counts[a] - 1);
    step[a] = d[a] > 0 ? 1 : -1;
    delta[a] = d[a] != 0 ? std::abs(1.0 / d[a]) : INFINITY;
    next[a] = d[a] > 0 ? (c[a] + 1 - o[a]) / d[a] : d[a] < 0 ? (c[a] - o[a]) / d[a] : INFINITY;
  }
  out.push_back({g.id(c[0], c[1], c[2]), -1});
  for (;;) {
    const int a = static_cast<int>(std::min_element(next.begin(), next.end()) - next.begin());
    if (next[a] >= t1) break;
    c[a] += step[a];
    if (c[a] < 0 || c[a] >= g.counts[a]) break;
    next[a] += delta[a];
    out.push_back({g.id(c[0], c[1], c[2]), a});
  }
  return out;
}

// ancestors[b][f]: f lies in front of b through some chain of front neighbours.
std::vector<std::vector<char>> ancestors(const VisibilityDag& dag) {
  const int n = dag.brick_count();
  std::vector<std::vector<char>> anc(n, std::vector<char>(n, 0));
  for (BrickId b : dag.topological_order())
    for (BrickId f : dag.front(b)) {
      if (f == kNoBrick) continue;
      anc[b][f] = 1;
      for (int x = 0; x < n; ++x) anc[b][x] |= anc[f][x];
    }
  return anc;
}

void expect_rays_consistent(const VisibilityDag& dag, const std::vector<std::pair<Vec, Vec>>& rays) {
  const auto anc = ancestors(dag);
  for (const auto& [o, d] : rays) {
    const auto seq = walk(dag.shape(), o, d);
    for (std::size_t i = 1; i < seq.size(); ++i) {
      const auto [prev, _] = seq[i - 1];
      const auto [cur, axis] = seq[i];
      ASSERT_EQ(dag.front(cur)[axis], prev) << "ray entered brick " << cur << " from " << prev << " on axis " << axis
                                            << " but that is not its front neighbour";
      for (std::size_t j = 0; j < i; ++j)
        ASSERT_FALSE(anc[seq[j].first][cur])
            << "brick " << cur << " is met after " << seq[j].first << ", which lies behind it";
    }
  }
}

GridShape random_grid(std::mt19937& rng) {
  std::uniform_int_distribution<int> n(1, 6);
  return GridShape{{n(rng), n(rng), n(rng)}};
}

TEST(VisibilityDag, PerspectiveRaysFromRandomEyesInsideAndOutsideMeetBricksInFrontNeighbourOrder) {
  std::mt19937 rng(7);
  std::normal_distribution<double> normal;
  for (int trial = 0; trial < 200; ++trial) {
    const GridShape g = random_grid(rng);
    Viewpoint v;
    for (int a = 0; a < 3; ++a) {
      // Half the eyes inside the grid, half outside; some exactly on a brick face.
      std::uniform_real_distribution<double> pos(trial % 2 ? 0.0 : -3.0, trial % 2 ? g.counts[a] : g.counts[a] + 3.0);
      v.eye[a] = trial % 7 == 0 ? std::round(pos(rng)) : pos(rng);
    }
    const VisibilityDag dag(g, v);
    std::vector<std::pair<Vec, Vec>> rays;
    for (int r = 0; r < 60; ++r) rays.push_back({v.eye, {normal(rng), normal(rng), normal(rng)}});
    expect_rays_consistent(dag, rays);
  }
}

TEST(VisibilityDag, OrthographicRaysMeetBricksInFrontNeighbourOrder) {
  std::mt19937 rng(11);
  std::normal_distribution<double> normal;
  std::uniform_real_distribution<double> unit(0, 1);
  for (int trial = 0; trial < 200; ++trial) {
    const GridShape g = random_grid(rng);
    Viewpoint v;
    v.orthographic = true;
    for (int a = 0; a < 3; ++a) v.direction[a] = trial % 5 == a ? 0.0 : normal(rng);
    if (v.direction == Vec{0, 0, 0}) v.direction = {0, 0, 1};
    const VisibilityDag dag(g, v);
    std::vector<std::pair<Vec, Vec>> rays;
    for (int r = 0; r < 60; ++r) {
      // Start far back along -direction from a random point of the grid.
      Vec p{unit(rng) * g.counts[0], unit(rng) * g.counts[1], unit(rng) * g.counts[2]};
      for (int a = 0; a < 3; ++a) p[a] -= 100 * v.direction[a];
      rays.push_back({p, v.direction});
    }
    expect_rays_consistent(dag, rays);
  }
}

TEST(VisibilityDag, IsAcyclicWithLevelsTheLongestFrontChain) {
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> pos(-2, 8);
  for (int trial = 0; trial < 100; ++trial) {
    const GridShape g = random_grid(rng);
    const VisibilityDag dag(g, Viewpoint{false, {pos(rng), pos(rng), pos(rng)}, {0, 0, 1}});
    const auto order = dag.topological_order();
    std::vector<int> at(dag.brick_count());
    for (std::size_t i = 0; i < order.size(); ++i) at[order[i]] = static_cast<int>(i);
    for (BrickId b = 0; b < dag.brick_count(); ++b) {
      int longest = 0;
      for (int a = 0; a < 3; ++a) {
        const BrickId f = dag.front(b)[a];
        if (f == kNoBrick) continue;
        EXPECT_LT(at[f], at[b]) << "front neighbour after its back neighbour";
        const auto& backs = dag.back(f);
        const auto slot = std::find(backs.begin(), backs.end(), b) - backs.begin();
        ASSERT_LT(slot, 6) << "brick " << b << " missing from the back neighbours of its front neighbour " << f;
        EXPECT_EQ(slot / 2, a);
        EXPECT_NE(dag.initial_flag(b) & dag.bit_towards(b, a), 0);
        longest = std::max(longest, dag.level(f) + 1);
      }
      EXPECT_EQ(dag.level(b), longest);
    }
  }
}

TEST(VisibilityDag, EyeInsideABrickGivesItBackNeighboursOnBothSidesOfEachAxis) {
  const VisibilityDag dag(GridShape{{3, 3, 3}}, Viewpoint{false, {1.5, 1.5, 1.5}, {0, 0, 1}});
  const BrickId centre = dag.shape().id(1, 1, 1);
  int backs = 0;
  for (BrickId c : dag.back(centre)) backs += c != kNoBrick;
  EXPECT_EQ(backs, 6);
  EXPECT_EQ(dag.level(centre), 0);
}

TEST(VisibilityDag, FlagBitsFollowSpecOrderMinusXPlusXMinusYPlusYMinusZPlusZ) {
  // Eye at the high corner: every front neighbour is i+1, so the "+" bits are set.
  const VisibilityDag high(GridShape{{2, 2, 2}}, Viewpoint{false, {5, 5, 5}, {0, 0, 1}});
  EXPECT_EQ(high.initial_flag(0), kPlusX | kPlusY | kPlusZ);
  EXPECT_EQ(high.initial_flag(7), 0);
  const VisibilityDag low(GridShape{{2, 2, 2}}, Viewpoint{false, {-1, -1, -1}, {0, 0, 1}});
  EXPECT_EQ(low.initial_flag(7), kMinusX | kMinusY | kMinusZ);
  EXPECT_EQ(low.initial_flag(0), 0);
}

}  // namespace
}  // namespace bc::sched
