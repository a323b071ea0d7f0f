#include "agent/frame_assets.h"

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/scene/scene_parser.h"

namespace bc {

using nlohmann::json;

json frame_terms(BrickDataMode mode, const VolumeInfo& info, const ValueRange& window) {
  return {{"data", mode == BrickDataMode::Inline ? "inline" : "shared"},
          {"window", {window.lo, window.hi}},
          {"volume",
           {{"dims", info.dims},
            {"spacing", {info.spacing.x, info.spacing.y, info.spacing.z}},
            {"origin", {info.origin.x, info.origin.y, info.origin.z}},
            {"type", std::string(to_string(info.type))}}}};
}

FrameAssets load_frame_assets(const std::string& scene_json, const std::string& terms_json, const FrameAssets* previous) {
  const json doc = json::parse(scene_json, nullptr, false);
  const json terms = json::parse(terms_json, nullptr, false);
  if (doc.is_discarded() || terms.is_discarded()) throw Error("scene message: not valid JSON");
  FrameAssets a;
  a.scene = parse_scene(doc, "scene from manager", "/");
  a.volume_key = doc.at("volume").dump();
  try {
    a.mode = terms.at("data").get<std::string>() == "inline" ? BrickDataMode::Inline : BrickDataMode::Shared;
    a.window = {terms.at("window").at(0).get<double>(), terms.at("window").at(1).get<double>()};
    const json& v = terms.at("volume");
    for (int i = 0; i < 3; ++i) {
      a.info.dims[i] = v.at("dims").at(i).get<std::int64_t>();
      a.info.spacing[i] = v.at("spacing").at(i).get<double>();
      a.info.origin[i] = v.at("origin").at(i).get<double>();
    }
    const auto type = parse_voxel_type(v.at("type").get<std::string>());
    if (!type) throw Error("scene message: unknown voxel type");
    a.info.type = *type;
  } catch (const json::exception& e) {
    throw Error(std::string("scene message: bad frame terms: ") + e.what());
  }
  if (a.mode == BrickDataMode::Shared) {
    if (previous && previous->volume && previous->volume_key == a.volume_key)
      a.volume = previous->volume;
    else
      a.volume = open_volume(a.scene.volume);
    const VolumeInfo& got = a.volume->info();
    if (got.dims != a.info.dims || got.type != a.info.type)
      throw Error("volume " + a.volume->describe() + ": differs from the manager's (dims or type)");
  }
  a.frame.emplace(a.scene, a.info, a.window);
  a.grid.emplace(a.info.dims, a.scene.render.brick_size);
  return a;
}

}  // namespace bc
