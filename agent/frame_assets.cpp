#include "agent/frame_assets.h"

#include <algorithm>
#include <limits>

#include <nlohmann/json.hpp>

#include "agent/frame_assets_decoded.h"
#include "host/error.h"
#include "host/scene/scene_parser.h"
#include "host/volume/volume_spec.h"

namespace bc {

using nlohmann::json;

json frame_terms(BrickDataMode mode, const VolumeInfo& info, const ValueRange& window, std::optional<Stripe> rows) {
  json terms = {{"data", mode == BrickDataMode::Inline ? "inline" : "shared"},
          {"window", {window.lo, window.hi}},
          {"volume",
           {{"dims", info.dims},
            {"spacing", {info.spacing.x, info.spacing.y, info.spacing.z}},
            {"origin", {info.origin.x, info.origin.y, info.origin.z}},
            {"type", std::string(to_string(info.type))}}}};
  if (rows) terms["rows"] = {rows->y0, rows->rows};
  return terms;
}

namespace {

std::shared_ptr<const VolumeSource> open_for(const Scene& scene, const std::string& key, OpenedVolume& opened) {
  if (!opened.volume || opened.key != key) opened = {key, open_brick_source(scene.volume)};
  return opened.volume;
}

}  // namespace

ValueRange window_of_ranges(const std::vector<BrickValueRange>& ranges) {
  ValueRange w{std::numeric_limits<double>::infinity(), -std::numeric_limits<double>::infinity()};
  for (const BrickValueRange& r : ranges)
    if (r.lo <= r.hi) {
      w.lo = std::min(w.lo, r.lo);
      w.hi = std::max(w.hi, r.hi);
    }
  return w.lo <= w.hi ? w : ValueRange{0.0, 0.0};
}

VolumeSurvey survey_volume(const std::string& scene_json, bool want_window, bool want_ranges, OpenedVolume& opened) {
  const json doc = json::parse(scene_json, nullptr, false);
  if (doc.is_discarded()) throw Error("survey message: not valid JSON");
  const Scene scene = parse_scene(doc, "scene from manager", "/");
  const auto volume = open_for(scene, doc.at("volume").dump(), opened);
  VolumeSurvey out;
  if (want_ranges) out.ranges = brick_ranges(scene.volume, *volume, BrickGrid(volume->info().dims, scene.render.brick_size));
  if (want_window) {
    // A procedural source's default window is its type's stored range, not its data's.
    if (out.ranges && scene.volume.kind != VolumeSpec::Kind::Procedural) out.window = window_of_ranges(*out.ranges);
    else out.window = volume->default_window();
  }
  return out;
}

FrameAssets load_frame_assets(const std::string& scene_json, const std::string& terms_json, OpenedVolume& opened) {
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
    if (terms.contains("rows")) {
      a.rows = Stripe{terms["rows"].at(0).get<int>(), terms["rows"].at(1).get<int>()};
      if (a.rows->y0 < 0 || a.rows->rows < 1) throw Error("scene message: bad frame terms: rows out of range");
    }
  } catch (const json::exception& e) {
    throw Error(std::string("scene message: bad frame terms: ") + e.what());
  }
  if (a.mode == BrickDataMode::Shared) {
    a.volume = open_for(a.scene, a.volume_key, opened);
    const VolumeInfo& got = a.volume->info();
    if (got.dims != a.info.dims || got.type != a.info.type)
      throw Error("volume " + a.volume->describe() + ": differs from the manager's (dims or type)");
  }
  a.frame.emplace(a.scene, a.info, a.window);
  a.grid.emplace(a.info.dims, a.scene.render.brick_size);
  return a;
}

}  // namespace bc
