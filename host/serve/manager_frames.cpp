#include "host/serve/manager_frames.h"

namespace bc {

ManagerFrames::ManagerFrames(const Scene& scene, ManagerOptions options) {
  options.on_progress = [this](int done, int total) {
    if (progress_) progress_(done, total);
  };
  manager_ = std::make_unique<Manager>(scene, std::move(options));
}

ManagedFrame ManagerFrames::render(const Scene& scene, const std::function<bool()>& superseded,
                                   const std::function<void(int, int)>& progress) {
  progress_ = progress;
  manager_->set_scene(scene);
  ManagedFrame f = manager_->render_frame(std::nullopt, superseded);
  progress_ = nullptr;
  return f;
}

}  // namespace bc
