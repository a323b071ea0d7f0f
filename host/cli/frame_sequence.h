#pragma once
// The outputs of an animation (contract §16): each frame's PNG, EXR and stats numbered from the
// names given (out.png -> out-0000.png ...), a progress line with the ETA over the whole
// animation, and, for -o NAME.mp4 or NAME.webm, the frames encoded by ffmpeg when it is installed.
#include <chrono>
#include <string>

#include <nlohmann/json.hpp>

#include "host/cli/frame_report.h"

namespace bc::cli {

// "out.png", 3 of 8 frames -> "out-0003.png" (at least 4 digits; more when there are more frames).
std::string numbered_path(const std::string& path, int index, int frames);

class FrameSequence {
 public:
  FrameSequence(const OutputOptions& output, int frames, double fps);
  // Writes frame i's outputs and prints its stats and the progress over the animation.
  void frame_done(int i, const FrameOutput& frame, const Scene& scene, const VolumeInfo& info,
                  const std::string& volume, nlohmann::json extra);
  // Encodes the video, if one was asked for (or says why not: the PNG frames stay).
  void finish();

 private:
  OutputOptions base_;
  std::string video_;  // -o NAME.mp4 / NAME.webm
  int frames_;
  double fps_;
  std::chrono::steady_clock::time_point t0_ = std::chrono::steady_clock::now();
};

}  // namespace bc::cli
