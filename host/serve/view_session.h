#pragma once
// One viewer session (docs/viewer.md): the scene the pages edit, and the render loop that turns
// each accepted change into a coarse frame and then, while nothing changes, the exact one. Page
// messages arrive on any thread; frames are rendered on the session's own thread; what the
// pages must hear goes to one listener (the HTTP server broadcasts it).
#include <array>
#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include <nlohmann/json.hpp>

#include "host/render/image.h"
#include "host/scene/scene.h"
#include "host/serve/coarse_model.h"
#include "host/serve/frame_source.h"
#include "host/volume/volume_info.h"

namespace bc {

class VolumeSource;

// What the page is told of the volume on connect.
struct VolumeFacts {
  VolumeInfo info;
  ValueRange window;                     // the effective window of the first scene
  ValueRange default_window;             // contract §1, for edits that remove the scene's window
  std::vector<std::uint64_t> histogram;  // over `window`
  std::string description;
};

struct SessionOptions {
  double coarse_budget_s = 0.06;
  // After a coarse frame, the exact one waits until the view has been still this long: started
  // during a drag it would be superseded at once, and the brick each agent was rendering for it
  // would delay the next coarse frame.
  double settle_s = 0.1;
  // A change this soon after the one before is taken as part of a drag and waits `settle_s`; an
  // isolated change (a click, a key, the first event of a drag) gets its exact frame as soon as
  // its coarse one is done, since nothing is expected to supersede it.
  double stream_gap_s = 0.5;
  // `render --quality`'s preview renderer (host/study/quality_choice.h).
  std::string quality_renderer = "cpu";
  std::string device;
  std::filesystem::path base_dir;  // relative paths in edits (none may change the volume)
};

// A frame the pages have been sent.
struct ShownFrame {
  nlohmann::json message;  // the `frame` message
  std::string png;         // its PNG (what the binary message carries)
  Image image;             // premultiplied RGBA, for /frame.exr
  std::array<double, 3> background{0, 0, 0};
  Scene scene;  // as rendered (a coarse frame's image and step)
  bool exact = false;
  std::uint64_t version = 0;
};

// One frame the session started, for tests and the note: which version, how it ended.
struct FrameRecord {
  std::uint64_t frame = 0;
  std::uint64_t version = 0;
  bool exact = false;
  bool superseded = false;
  bool failed = false;
  double seconds = 0;
  int late_results = 0;
};

class ViewSession {
 public:
  // `listener(message, png)`: a text message for every page, with the PNG that follows it when
  // it is a frame. Called from the session's thread and from receive()'s caller.
  using Listener = std::function<void(const nlohmann::json& message, const std::string* png)>;

  ViewSession(const Scene& scene, VolumeFacts facts, std::unique_ptr<FrameSource> frames,
              std::shared_ptr<const VolumeSource> volume, SessionOptions options);
  ~ViewSession();  // stops the render loop
  ViewSession(const ViewSession&) = delete;
  ViewSession& operator=(const ViewSession&) = delete;

  void set_listener(Listener listener);
  void start();  // the render loop, on its own thread
  void stop();

  // A page message: returns the answer for its sender (ack or error). An accepted change is
  // told to every page (a `scene` message) and supersedes the frame in flight.
  nlohmann::json receive(std::string_view text);

  nlohmann::json hello() const;
  // What `brickcast render` would render for the current version (the quality choice applied).
  nlohmann::json scene_document() const;
  std::shared_ptr<const ShownFrame> shown() const;
  std::uint64_t version() const { return version_.load(); }

  // Blocks until the exact frame of the current version is shown (or the timeout passes).
  bool wait_for_exact(double timeout_s) const;
  std::vector<FrameRecord> records() const;

 private:
  struct Work {
    std::uint64_t version;
    Scene scene;  // as the version stands, the quality choice applied
    std::optional<CoarseChoice> coarse;
  };
  void loop();
  std::optional<Work> next_work();  // under mutex_
  void render(const Work& w);
  void publish(const Work& w, std::uint64_t number, ManagedFrame f, double seconds);
  void emit(const nlohmann::json& m, const std::string* png = nullptr);
  Scene effective_scene() const;  // under mutex_
  void apply_quality_choice();    // on the render thread, when the quality target changed

  const Scene initial_;
  const VolumeFacts facts_;
  std::unique_ptr<FrameSource> frames_;
  std::shared_ptr<const VolumeSource> volume_;
  const SessionOptions o_;

  mutable std::mutex mutex_;
  mutable std::condition_variable changed_;
  Scene scene_;
  std::optional<double> quality_psnr_;
  std::optional<double> quality_done_for_;  // the target quality_render_ was chosen for
  std::optional<RenderSettings> quality_render_;
  nlohmann::json quality_report_;
  std::atomic<std::uint64_t> version_{1};
  std::uint64_t coarse_version_ = 0;  // the last version a coarse frame was made (or skipped) for
  std::uint64_t exact_version_ = 0;   // the last version whose exact frame is shown (or failed)
  std::chrono::steady_clock::time_point last_change_{};
  std::chrono::steady_clock::time_point exact_not_before_{};  // settle_s after a change in a drag
  std::shared_ptr<const ShownFrame> shown_;
  std::vector<FrameRecord> records_;
  std::uint64_t next_frame_ = 1;
  int superseded_ = 0;
  CoarseModel model_;
  std::atomic<bool> stop_{false};  // set under mutex_ (the loop waits on it), read anywhere

  std::mutex listener_mutex_;
  Listener listener_;
  std::jthread thread_;
};

}  // namespace bc
