#pragma once
// The viewer's frames rendered by one manager over a warm pool: agents, their brick caches and
// the volume survey stay between frames; each frame only sends the new scene.
#include <memory>

#include "host/manager/manager.h"
#include "host/serve/frame_source.h"

namespace bc {

class ManagerFrames : public FrameSource {
 public:
  // `options.on_progress` is taken over (the session's progress goes through it).
  ManagerFrames(const Scene& scene, ManagerOptions options);
  ManagedFrame render(const Scene& scene, const std::function<bool()>& superseded,
                      const std::function<void(int, int)>& progress) override;
  Manager& manager() { return *manager_; }

 private:
  std::function<void(int, int)> progress_;
  std::unique_ptr<Manager> manager_;
};

}  // namespace bc
