// contract §5: with shading or pre-integration on, a frame reads each brick with exactly its ghost
// layers (FrameSetup::ghost, the one source of it), never the whole volume.
#include <gtest/gtest.h>

#include <mutex>
#include <vector>

#include "agent/cpu/cpu_brick_renderer.h"
#include "host/composite/cpu_compositor.h"
#include "host/frame/local_frame.h"
#include "tests/render/test_scenes.h"

namespace bc {
namespace {

// A real volume that remembers which boxes were read from it.
class RecordingVolume final : public VolumeSource {
 public:
  explicit RecordingVolume(std::unique_ptr<VolumeSource> inner) : inner_(std::move(inner)) {}
  const VolumeInfo& info() const override { return inner_->info(); }
  void read(const GridBox& box, std::span<std::byte> dst) const override {
    {
      std::lock_guard lock(mutex_);
      boxes_.push_back(box);
    }
    inner_->read(box, dst);
  }
  ValueRange default_window() const override { return inner_->default_window(); }
  std::string describe() const override { return inner_->describe(); }
  std::vector<GridBox> boxes() const {
    std::lock_guard lock(mutex_);
    return boxes_;
  }

 private:
  std::unique_ptr<VolumeSource> inner_;
  mutable std::mutex mutex_;
  mutable std::vector<GridBox> boxes_;
};

TEST(GhostReads, EachBrickIsReadWithExactlyTheFramesGhostLayers) {
  RecordingVolume volume(test::smooth_volume({37, 53, 29}, VoxelType::UInt8));
  const ValueRange window = volume.default_window();
  struct Case {
    bool shading, preintegrated;
    double step;
    int ghost;
  };
  for (const Case c :
       {Case{false, false, 2, 0}, Case{true, false, 0.5, 1}, Case{false, true, 2, 2}, Case{true, true, 2.5, 3}}) {
    Scene scene = test::perspective_scene(volume.info(), {-30, -45, 60});
    scene.render.brick_size = 16;
    scene.render.step = c.step;
    scene.shading.enabled = c.shading;
    scene.render.preintegrated = c.preintegrated;
    const FrameSetup frame(scene, volume.info(), window);
    ASSERT_EQ(frame.ghost, c.ghost);
    const BrickGrid grid(volume.info().dims, 16);
    const std::size_t before = volume.boxes().size();
    CpuBrickRenderer renderer(2);
    CpuCompositor compositor;
    const FrameOutput out = render_local_frame(frame, volume, renderer, compositor);
    const auto boxes = volume.boxes();
    ASSERT_EQ(boxes.size() - before, std::size_t(out.stats.bricks_rendered));
    for (std::size_t i = before; i < boxes.size(); ++i) {
      bool matches = false;
      for (std::int64_t id = 0; id < grid.brick_count() && !matches; ++id)
        matches = boxes[i] == grid.points(grid.index(id), c.ghost);
      EXPECT_TRUE(matches) << "a read box is not a brick with " << c.ghost << " ghost layers";
      EXPECT_LT(boxes[i].count(), volume.info().point_count() / 4) << "a brick read far more than its own points";
    }
  }
}

}  // namespace
}  // namespace bc
