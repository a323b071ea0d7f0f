#pragma once
// What every frame-producing command writes: PNG, EXR, stats JSON and a summary on stdout.
#include <string>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "host/frame/local_frame.h"
#include "host/scene/scene.h"

namespace bc::cli {

struct OutputOptions {
  std::string png = "brickcast.png";
  std::string exr;
  std::string stats;
  bool srgb = false;
};

void add_output_options(CLI::App* cmd, OutputOptions& o);

// Stats JSON: the frame's figures, the settings, and `extra` (e.g. per-agent figures).
void write_outputs(const OutputOptions& o, const FrameOutput& frame, const Scene& scene, const std::string& volume,
                   const nlohmann::json& extra = nlohmann::json::object());

}  // namespace bc::cli
