// contract §5.2: runs of bricks. The scheduler is given a coarser grid whose cells are runs, with
// the eye divided by a run's extent on each axis; that DAG must be the brick DAG with each run's
// bricks merged into one cell, for eyes outside, inside and on the face planes, and the order
// inside a run must follow the brick DAG.
#include <gtest/gtest.h>

#include <algorithm>
#include <set>

#include <nlohmann/json.hpp>

#include "host/frame/brick_runs.h"
#include "host/frame/local_frame.h"
#include "host/scene/scene_parser.h"

namespace bc {
namespace {

// 49 x 41 x 57 points in bricks of 8: 6 x 5 x 7 bricks, no count a multiple of 4.
FrameSetup frame_for(const std::string& projection, const std::array<double, 3>& eye,
                     const std::array<double, 3>& target) {
  const nlohmann::json doc = {
      {"volume", {{"procedural", "marschner-lobb"}, {"dims", {49, 41, 57}}, {"type", "uint8"}}},
      {"transfer_function", {{"points", {{0, 0, 0, 0, 0.1}, {1, 1, 1, 1, 0.5}}}}},
      {"camera", {{"projection", projection}, {"eye", eye}, {"target", target}, {"up", {0.3, 0.2, 1}}, {"height", 80}}},
      {"image", {{"width", 8}, {"height", 8}}},
      {"render", {{"brick_size", 8}}}};
  const Scene scene = parse_scene(doc, "runs test", "/");
  VolumeInfo info;
  info.dims = {49, 41, 57};
  return FrameSetup(scene, info, ValueRange{0, 255});
}

std::vector<FrameSetup> views() {
  std::vector<FrameSetup> v;
  const std::vector<std::array<double, 3>> eyes{{120, -70, 90},  // outside
                                                {20, 27, 30},    // inside, within a brick
                                                {16, 24, 32},   // inside, on face planes of every axis (multiples of 8)
                                                {-30, 20, 28},  // outside, inside the slabs of y and z
                                                {8, -40, 200}};  // outside, on a face plane of x
  for (const auto& e : eyes) {
    v.push_back(frame_for("perspective", e, {24.3, 20.1, 28.7}));
    v.push_back(frame_for("orthographic", e, {24.3, 20.1, 28.7}));
  }
  return v;
}

TEST(BrickRuns, TheRunDagIsTheBrickDagWithEachRunMerged) {
  for (const FrameSetup& frame : views()) {
    const BrickGrid grid(frame.volume.dims, 8);
    const sched::VisibilityDag bricks = visibility_dag(frame, grid);
    for (int axis = 0; axis < 3; ++axis)
      for (int length : {1, 2, 3, 4, 7}) {
        const RunGrid runs(grid, axis, length);
        const sched::VisibilityDag dag = visibility_dag(frame, grid, runs);
        ASSERT_EQ(dag.brick_count(), runs.run_count());
        for (sched::BrickId r = 0; r < dag.brick_count(); ++r) {
          const BrickRun run = runs.run(r);
          for (int a = 0; a < 3; ++a) {
            // The runs in front of this run's bricks on axis a, outside the run itself.
            std::set<sched::BrickId> fronts;
            for (int i = 0; i < run.length; ++i) {
              Index3 b = run.first;
              b[axis] += i;
              ASSERT_EQ(runs.run_of(b), r);
              const sched::BrickId f = bricks.front(sched::BrickId(grid.id(b)))[a];
              if (f != sched::kNoBrick && runs.run_of(grid.index(f)) != r)
                fronts.insert(sched::BrickId(runs.run_of(grid.index(f))));
            }
            ASSERT_LE(fronts.size(), 1u) << "axis " << a;
            const sched::BrickId expected = fronts.empty() ? sched::kNoBrick : *fronts.begin();
            EXPECT_EQ(dag.front(r)[a], expected) << "run " << r << " axis " << a << " length " << length;
          }
        }
      }
  }
}

TEST(BrickRuns, BricksInsideARunComeInTheBrickDagsOrder) {
  for (const FrameSetup& frame : views()) {
    const BrickGrid grid(frame.volume.dims, 8);
    const sched::VisibilityDag bricks = visibility_dag(frame, grid);
    for (int axis = 0; axis < 3; ++axis) {
      const RunGrid runs(grid, axis, 4);
      for (std::int64_t r = 0; r < runs.run_count(); ++r) {
        const BrickRun run = runs.run(r);
        const std::vector<Index3> order = bricks_in_order(frame, grid, run);
        ASSERT_EQ(int(order.size()), run.length);
        for (std::size_t i = 0; i < order.size(); ++i) {
          EXPECT_EQ(runs.run_of(order[i]), r);
          const sched::BrickId f = bricks.front(sched::BrickId(grid.id(order[i])))[axis];
          if (f == sched::kNoBrick || runs.run_of(grid.index(f)) != r) continue;
          const auto at = std::find(order.begin(), order.end(), grid.index(f));
          EXPECT_LT(at - order.begin(), std::ptrdiff_t(i)) << "brick " << grid.id(order[i]) << " before its front";
        }
      }
    }
  }
}

TEST(BrickRuns, TheRunAxisIsTheViewsLargestComponentInGridUnits) {
  EXPECT_EQ(run_axis(frame_for("orthographic", {24, 20, 200}, {24.3, 20.1, 28.7})), 2);
  EXPECT_EQ(run_axis(frame_for("perspective", {-100, 25, 30}, {24.3, 20.1, 28.7})), 0);
  EXPECT_EQ(run_axis(frame_for("perspective", {20, 100, 40}, {24.3, 20.1, 28.7})), 1);
}

TEST(BrickRuns, ARunOutsideTheGridIsNamedAsSuch) {
  const BrickGrid grid({49, 41, 57}, 8);  // 6 x 5 x 7 bricks
  EXPECT_EQ(check_run(grid, 0, 0, 6), "");
  EXPECT_NE(check_run(grid, 1, 0, 6).find("leaves the grid on axis 0"), std::string::npos);
  EXPECT_NE(check_run(grid, 210, 0, 1).find("first brick 210 of 210"), std::string::npos);
  EXPECT_NE(check_run(grid, 0, 2, 0).find("run length 0"), std::string::npos);
  EXPECT_NE(check_run(grid, 0, 2, 65).find("run length 65"), std::string::npos);
  EXPECT_THROW(RunGrid(grid, 0, 0), std::exception);
}

}  // namespace
}  // namespace bc
