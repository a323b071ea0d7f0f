#pragma once
// What every frame-producing command writes: PNG, EXR, stats JSON and a summary on stdout.
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "host/frame/local_frame.h"
#include "host/frame/stripes.h"
#include "host/image_io/png_stream_writer.h"
#include "host/scene/scene.h"
#include "host/volume/volume_info.h"

namespace bc::cli {

struct OutputOptions {
  std::string png = "brickcast.png";
  std::string exr;
  std::string stats;
  bool srgb = false;
  std::uint64_t image_budget_mib = kDefaultImageBudgetBytes >> 20;  // --image-budget
  std::uint64_t image_budget_bytes() const { return image_budget_mib << 20; }
};

void add_output_options(CLI::App* cmd, OutputOptions& o);

// The stripes a frame of the scene is rendered in under --image-budget (one: the whole image).
std::vector<Stripe> output_stripes(const OutputOptions& o, const Scene& scene);

// The images of a striped frame, fed stripe by stripe, top to bottom: the PNG row by row (never
// whole in memory), the EXR assembled whole because tinyexr writes only whole images, and so
// refused up front when it does not fit the budget.
class StripedOutputs {
 public:
  // Throws, naming the memory needed, when --exr would not fit --image-budget.
  StripedOutputs(const OutputOptions& o, const Scene& scene);
  void add(const Stripe& stripe, const Image& rows);
  void finish();  // writes the EXR and puts the PNG in place

 private:
  const OutputOptions& o_;
  std::unique_ptr<PngStreamWriter> png_;
  std::optional<Image> exr_;
};

// One frame from its stripes' figures: counts and times add up (bricks_total does not).
void add_stripe_stats(FrameStats& total, const FrameStats& stripe);

// Stats JSON: the frame's figures, the settings, and `extra` (e.g. per-agent figures). The
// images are written from frame.image unless it is empty (a striped frame wrote them already).
void write_outputs(const OutputOptions& o, const FrameOutput& frame, const Scene& scene, const VolumeInfo& info,
                   const std::string& volume, const nlohmann::json& extra = nlohmann::json::object());

}  // namespace bc::cli
