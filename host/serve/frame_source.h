#pragma once
// What renders the viewer's frames. The session (view_session.h) asks for one frame at a time
// and may supersede it; ManagerFrames (manager_frames.h) renders with a manager and its agents.
#include <functional>

#include "host/manager/manager.h"
#include "host/scene/scene.h"

namespace bc {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // Renders `scene` (same volume as every earlier call). `superseded` is asked while it renders:
  // true abandons the frame (the result's `superseded` is set). `progress` gets (bricks
  // composited or skipped, total) as the frame advances. Throws bc::Error when it cannot finish.
  virtual ManagedFrame render(const Scene& scene, const std::function<bool()>& superseded,
                              const std::function<void(int, int)>& progress) = 0;
};

}  // namespace bc
