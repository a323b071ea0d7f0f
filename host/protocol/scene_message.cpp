#include "host/protocol/scene_message.h"

#include <cmath>

#include "host/error.h"

namespace bc {

using nlohmann::json;

nlohmann::json scene_document(const Scene& s) {
  json volume;
  const VolumeSpec& v = s.volume;
  switch (v.kind) {
    case VolumeSpec::Kind::File:
      volume = {{"file", v.path.string()}};
      break;
    case VolumeSpec::Kind::Raw:
      volume = {{"raw", v.path.string()},
                {"dims", v.dims},
                {"type", std::string(to_string(v.type))},
                {"endian", v.endian == std::endian::big ? "big" : "little"},
                {"header_bytes", v.header_bytes}};
      break;
    case VolumeSpec::Kind::Procedural:
      volume = {{"procedural", v.procedural}, {"dims", v.dims}, {"type", std::string(to_string(v.type))}};
      break;
    case VolumeSpec::Kind::Hdf5:
      volume = {{"hdf5", v.path.string()}};
      if (!v.dataset.empty()) volume["dataset"] = v.dataset;
      break;
    case VolumeSpec::Kind::Zarr:
      volume = {{"zarr", v.path.string()}, {"level", v.level}};
      break;
    case VolumeSpec::Kind::Dicom:
      volume = {{"dicom", v.path.string()}};
      if (!v.series.empty()) volume["series"] = v.series;
      break;
  }
  if (v.axes_xyz) volume["axes"] = "xyz";
  if (v.spacing) volume["spacing"] = {v.spacing->x, v.spacing->y, v.spacing->z};
  if (v.origin) volume["origin"] = {v.origin->x, v.origin->y, v.origin->z};
  json points = json::array();
  for (const TfPoint& p : s.transfer_function.points()) points.push_back({p.s, p.r, p.g, p.b, p.a});
  const Camera& c = s.camera;
  json camera = {{"projection", c.projection == Camera::Projection::Orthographic ? "orthographic" : "perspective"},
                 {"eye", {c.eye.x, c.eye.y, c.eye.z}},
                 {"target", {c.target.x, c.target.y, c.target.z}},
                 {"up", {c.up.x, c.up.y, c.up.z}},
                 {"fov_y", c.fov_y}};
  if (c.projection == Camera::Projection::Orthographic) camera["height"] = c.height;
  // contract §2.1: an unresolved default goes as such (a survey's scene); resolved, as points.
  const json tf = s.histogram_tf ? json{{"auto", s.histogram_tf->preset},
                                        {"percentiles", {s.histogram_tf->low, s.histogram_tf->high}}}
                                 : json{{"points", points}};
  json doc = {{"volume", volume},
              {"transfer_function", tf},
              {"camera", camera},
              {"image", {{"width", s.image.width}, {"height", s.image.height}, {"background", s.image.background}}},
              {"render",
               {{"step", s.render.step},
                {"tau", s.render.tau},
                {"interpolation", to_string(s.render.interpolation)},
                {"tile_format", to_string(s.render.tile_format)},
                {"brick_size", s.render.brick_size},
                {"reference_distance", s.render.reference_distance}}}};
  doc["render"]["skip_empty"] = s.render.skip_empty;
  doc["render"]["skip_opaque"] = s.render.skip_opaque;
  doc["render"]["pass_alpha"] = s.render.pass_alpha;
  doc["render"]["skip_macrocells"] = s.render.skip_macrocells;
  doc["render"]["preintegrated"] = s.render.preintegrated;
  doc["render"]["preintegration_table"] = s.render.preintegration_table;
  doc["render"]["jitter"] = s.render.jitter;
  doc["render"]["jitter_seed"] = s.render.jitter_seed;
  doc["render"]["lod_max_level"] = s.render.lod_max_level;
  doc["render"]["lod_pixel_ratio"] = s.render.lod_pixel_ratio;
  doc["shading"] = {{"enabled", s.shading.enabled},
                    {"ambient", s.shading.ambient},
                    {"diffuse", s.shading.diffuse},
                    {"specular", s.shading.specular},
                    {"shininess", s.shading.shininess}};
  if (s.window) doc["window"] = *s.window;
  return doc;
}

json write_frame_terms(const FrameTerms& t) {
  const VolumeInfo& info = t.info;
  json terms = {{"data", t.mode == BrickDataMode::Inline ? "inline" : "shared"},
                {"window", {t.window.lo, t.window.hi}},
                {"volume",
                 {{"dims", info.dims},
                  {"spacing", {info.spacing.x, info.spacing.y, info.spacing.z}},
                  {"origin", {info.origin.x, info.origin.y, info.origin.z}},
                  {"type", std::string(to_string(info.type))}}}};
  if (t.rows) terms["rows"] = {t.rows->y0, t.rows->rows};
  return terms;
}

FrameTerms read_frame_terms(const json& terms) {
  FrameTerms t;
  try {
    const std::string data = terms.at("data").get<std::string>();
    if (data != "inline" && data != "shared")
      throw Error("scene message: bad frame terms: data is neither inline nor shared");
    t.mode = data == "inline" ? BrickDataMode::Inline : BrickDataMode::Shared;
    t.window = {terms.at("window").at(0).get<double>(), terms.at("window").at(1).get<double>()};
    if (!(std::isfinite(t.window.lo) && std::isfinite(t.window.hi) && t.window.lo <= t.window.hi))
      throw Error("scene message: bad frame terms: window is not finite lo <= hi");
    const json& v = terms.at("volume");
    for (int i = 0; i < 3; ++i) {
      t.info.dims[i] = v.at("dims").at(i).get<std::int64_t>();
      t.info.spacing[i] = v.at("spacing").at(i).get<double>();
      t.info.origin[i] = v.at("origin").at(i).get<double>();
      if (t.info.dims[i] < 2 || t.info.dims[i] > (std::int64_t(1) << 31))
        throw Error("scene message: bad frame terms: volume dims out of range");
      if (!(std::isfinite(t.info.spacing[i]) && t.info.spacing[i] > 0 && std::isfinite(t.info.origin[i])))
        throw Error("scene message: bad frame terms: volume spacing or origin not finite (spacing > 0)");
    }
    const auto type = parse_voxel_type(v.at("type").get<std::string>());
    if (!type) throw Error("scene message: unknown voxel type");
    t.info.type = *type;
    if (terms.contains("rows")) {
      t.rows = Stripe{terms["rows"].at(0).get<int>(), terms["rows"].at(1).get<int>()};
      if (t.rows->y0 < 0 || t.rows->rows < 1) throw Error("scene message: bad frame terms: rows out of range");
    }
  } catch (const json::exception& e) {
    throw Error(std::string("scene message: bad frame terms: ") + e.what());
  }
  return t;
}

}  // namespace bc
