#include "host/scene/scene_parser.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/json_input.h"
#include "host/scene/camera_framing.h"
#include "host/scene/tf_sources.h"
#include "host/volume/volume_source.h"

namespace bc {

using nlohmann::json;

namespace {

// A JSON object being read: remembers its key path for messages and which keys were used, so
// that finish() can refuse the unknown ones.
class ObjectReader {
 public:
  ObjectReader(const json& j, std::string path, const std::string& source)
      : j_(j), path_(std::move(path)), source_(source) {
    if (!j.is_object()) fail(path_.empty() ? "the scene must be a JSON object" : "must be an object");
  }

  [[noreturn]] void fail(const std::string& message, const std::string& key = {}) const {
    const std::string where = key.empty() ? path_ : (path_.empty() ? key : path_ + "." + key);
    throw Error(source_ + ": " + (where.empty() ? "" : where + ": ") + message);
  }

  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }

  bool has(const std::string& key) {
    used_.insert(key);
    return j_.contains(key);
  }

  const json& raw(const std::string& key) {
    used_.insert(key);
    if (!j_.contains(key)) fail("missing", key);
    return j_.at(key);
  }

  ObjectReader object(const std::string& key) { return ObjectReader(raw(key), key_path(key), source_); }

  double number(const std::string& key, double lo, double hi) {
    const json& v = raw(key);
    if (!v.is_number()) fail("must be a number, got " + brief_json(v), key);
    const double x = v.get<double>();
    if (!std::isfinite(x) || x < lo || x > hi)
      fail("out of range: " + brief_json(v) + " (allowed " + num(lo) + " .. " + num(hi) + ")", key);
    return x;
  }
  double number(const std::string& key, double lo, double hi, double fallback) {
    return has(key) ? number(key, lo, hi) : fallback;
  }

  std::int64_t integer(const std::string& key, std::int64_t lo, std::int64_t hi) {
    const json& v = raw(key);
    if (!v.is_number_integer()) fail("must be an integer, got " + brief_json(v), key);
    const auto x = v.get<std::int64_t>();
    if (x < lo || x > hi)
      fail("out of range: " + brief_json(v) + " (allowed " + std::to_string(lo) + " .. " + std::to_string(hi) + ")",
           key);
    return x;
  }

  bool boolean(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_boolean()) fail("must be true or false, got " + brief_json(v), key);
    return v.get<bool>();
  }

  std::string string(const std::string& key) {
    const json& v = raw(key);
    if (!v.is_string()) fail("must be a string, got " + brief_json(v), key);
    return v.get<std::string>();
  }

  template <std::size_t N>
  std::array<double, N> numbers(const std::string& key, double lo, double hi) {
    const json& v = raw(key);
    if (!v.is_array() || v.size() != N)
      fail("must be an array of " + std::to_string(N) + " numbers, got " + brief_json(v), key);
    std::array<double, N> out{};
    for (std::size_t i = 0; i < N; ++i) {
      if (!v[i].is_number()) fail("must be an array of " + std::to_string(N) + " numbers, got " + brief_json(v), key);
      out[i] = v[i].get<double>();
      if (!std::isfinite(out[i]) || out[i] < lo || out[i] > hi)
        fail("element " + std::to_string(i) + " out of range: " + brief_json(v[i]) + " (allowed " + num(lo) + " .. " +
                 num(hi) + ")",
             key);
    }
    return out;
  }

  template <typename E>
  E choice(const std::string& key, std::initializer_list<std::pair<const char*, E>> options) {
    const std::string s = string(key);
    std::string names;
    for (const auto& [name, value] : options) {
      if (s == name) return value;
      names += (names.empty() ? "" : ", ") + std::string(name);
    }
    fail("unknown value \"" + s + "\" (one of: " + names + ")", key);
  }

  void finish() const {
    for (auto it = j_.begin(); it != j_.end(); ++it)
      if (!used_.count(it.key())) fail("unknown key", it.key());
  }

 private:
  static std::string num(double x) {
    if (std::isinf(x)) return x > 0 ? "inf" : "-inf";
    json j = x;
    return j.dump();
  }

  const json& j_;
  std::string path_;
  const std::string& source_;
  std::set<std::string> used_;
};

constexpr double kHuge = 1e30;
// Far more than any editor makes; bounds the per-frame table work and the scene message.
constexpr std::size_t kMaxTfPoints = 4096;

glm::dvec3 vec3(const std::array<double, 3>& a) { return {a[0], a[1], a[2]}; }

Index3 dims_of(ObjectReader& r, const std::string& key) {
  const json& v = r.raw(key);
  if (!v.is_array() || v.size() != 3) r.fail("must be an array of 3 integers, got " + brief_json(v), key);
  Index3 d{};
  for (int a = 0; a < 3; ++a) {
    if (!v[a].is_number_integer()) r.fail("must be an array of 3 integers, got " + brief_json(v), key);
    d[a] = v[a].get<std::int64_t>();
    if (d[a] < 2)
      r.fail("axis " + std::to_string(a) + " is " + brief_json(v[a]) +
                 ": every axis needs at least 2 grid points (a size-1 axis has no cells)",
             key);
    if (d[a] > (std::int64_t(1) << 31)) r.fail("axis " + std::to_string(a) + " is too large: " + brief_json(v[a]), key);
  }
  return d;
}

VolumeSpec parse_volume(ObjectReader r, const std::filesystem::path& base_dir) {
  VolumeSpec v;
  auto path_of = [&](const std::string& key) {
    std::filesystem::path p = r.string(key);
    return p.is_absolute() ? p : base_dir / p;
  };
  auto type_of = [&]() {
    const std::string t = r.string("type");
    const auto vt = parse_voxel_type(t);
    if (!vt) r.fail("unsupported voxel type \"" + t + "\" (one of: uint8, uint16, int16, float32)", "type");
    return *vt;
  };
  // A folder given as "dir/" names the folder itself (its name, not "", keys the caches).
  auto folder_of = [&](const std::string& key) {
    std::filesystem::path p = path_of(key).lexically_normal();
    return p.has_filename() ? p : p.parent_path();
  };
  const int kinds = int(r.has("file")) + int(r.has("raw")) + int(r.has("procedural")) + int(r.has("hdf5")) +
                    int(r.has("zarr")) + int(r.has("dicom"));
  if (kinds != 1) r.fail("needs exactly one of \"file\", \"raw\", \"procedural\", \"hdf5\", \"zarr\", \"dicom\"");
  if (r.has("hdf5")) {
    v.kind = VolumeSpec::Kind::Hdf5;
    v.path = path_of("hdf5");
    if (r.has("dataset")) {
      v.dataset = r.string("dataset");
      if (v.dataset.empty()) r.fail("must name a dataset (\"/group/name\")", "dataset");
    }
  } else if (r.has("zarr")) {
    v.kind = VolumeSpec::Kind::Zarr;
    v.path = folder_of("zarr");
    if (r.has("level")) v.level = r.integer("level", 0, 63);
  } else if (r.has("dicom")) {
    v.kind = VolumeSpec::Kind::Dicom;
    v.path = folder_of("dicom");
    if (r.has("series")) v.series = r.string("series");
  } else if (r.has("file")) {
    v.kind = VolumeSpec::Kind::File;
    v.path = path_of("file");
  } else if (r.has("raw")) {
    v.kind = VolumeSpec::Kind::Raw;
    v.path = path_of("raw");
    v.dims = dims_of(r, "dims");
    v.type = type_of();
    v.endian = r.has("endian")
                   ? r.choice<std::endian>("endian", {{"little", std::endian::little}, {"big", std::endian::big}})
                   : std::endian::little;
    if (r.has("header_bytes")) v.header_bytes = r.integer("header_bytes", 0, std::int64_t(1) << 40);
  } else {
    v.kind = VolumeSpec::Kind::Procedural;
    v.procedural =
        r.choice<std::string>("procedural", {{"shepp-logan", "shepp-logan"}, {"marschner-lobb", "marschner-lobb"}});
    v.dims = dims_of(r, "dims");
    v.type = r.has("type") ? type_of() : VoxelType::UInt8;
  }
  if (r.has("axes")) {
    if (v.kind != VolumeSpec::Kind::Hdf5 && v.kind != VolumeSpec::Kind::Zarr)
      r.fail("applies to \"hdf5\" and \"zarr\" volumes only (C-order arrays)", "axes");
    v.axes_xyz = r.choice<bool>("axes", {{"zyx", false}, {"xyz", true}});
  }
  if (r.has("spacing")) {
    v.spacing = vec3(r.numbers<3>("spacing", 0, kHuge));
    if (v.spacing->x <= 0 || v.spacing->y <= 0 || v.spacing->z <= 0) r.fail("must be positive", "spacing");
  }
  if (r.has("origin")) v.origin = vec3(r.numbers<3>("origin", -kHuge, kHuge));
  r.finish();
  return v;
}

std::vector<TfPoint> parse_points(ObjectReader& r) {
  const json& pts = r.raw("points");
  if (!pts.is_array() || pts.empty()) r.fail("must be a non-empty array of [s, r, g, b, a]", "points");
  if (pts.size() > kMaxTfPoints)
    r.fail(std::to_string(pts.size()) + " control points (at most " + std::to_string(kMaxTfPoints) + ")", "points");
  std::vector<TfPoint> points;
  for (std::size_t i = 0; i < pts.size(); ++i) {
    const json& p = pts[i];
    const std::string where = "points[" + std::to_string(i) + "]";
    if (!p.is_array() || p.size() != 5) r.fail("must be [s, r, g, b, a], got " + brief_json(p), where);
    double v[5];
    for (int c = 0; c < 5; ++c) {
      if (!p[c].is_number()) r.fail("must be [s, r, g, b, a] numbers, got " + brief_json(p), where);
      v[c] = p[c].get<double>();
      if (!(v[c] >= 0 && v[c] <= 1)) r.fail("values must lie in [0, 1], got " + brief_json(p), where);
    }
    if (!points.empty() && v[0] < points.back().s)
      r.fail("s must not decrease (contract §2), got " + brief_json(p), where);
    points.push_back({v[0], v[1], v[2], v[3], v[4]});
  }
  return points;
}

// contract §2's points, given as such, as a built-in preset, or as a ParaView colour map; a map
// in data values is placed over the scene's window, which it sets when the scene has none.
TransferFunction parse_transfer_function(ObjectReader r, const std::filesystem::path& base_dir,
                                         std::optional<std::array<double, 2>>& window,
                                         std::optional<HistogramTf>& histogram_tf) {
  const int kinds = int(r.has("points")) + int(r.has("preset")) + int(r.has("paraview")) + int(r.has("auto"));
  if (kinds != 1)
    r.fail(
        "needs exactly one of \"points\", \"preset\", \"paraview\", \"auto\" (with --set, replace the whole "
        "object: --set 'transfer_function={\"preset\": \"grey\"}')");
  if (r.has("auto")) {
    // contract §2.1: resolved once the histogram is known; the preset's points stand in until then.
    HistogramTf tf;
    tf.preset = r.string("auto");
    const TfPreset* preset = find_tf_preset(tf.preset);
    if (!preset) r.fail("unknown preset \"" + tf.preset + "\" (one of: " + tf_preset_names() + ")", "auto");
    if (r.has("percentiles")) {
      const auto p = r.numbers<2>("percentiles", 0, 100);
      if (p[1] < p[0]) r.fail("high must not be below low, got " + brief_json(r.raw("percentiles")), "percentiles");
      tf.low = p[0];
      tf.high = p[1];
    }
    r.finish();
    histogram_tf = tf;
    return TransferFunction(preset->points);
  }
  auto place = [&](const std::vector<TfPoint>& data) {
    if (!window) window = std::array<double, 2>{data.front().s, data.back().s};
    return points_over_window(data, (*window)[0], (*window)[1]);
  };
  std::vector<TfPoint> points;
  if (r.has("points")) {
    points = parse_points(r);
  } else if (r.has("preset")) {
    const std::string name = r.string("preset");
    const TfPreset* preset = find_tf_preset(name);
    if (!preset) r.fail("unknown preset \"" + name + "\" (one of: " + tf_preset_names() + ")", "preset");
    points = preset->points;
    if (r.has("window")) {
      const auto w = r.numbers<2>("window", -kHuge, kHuge);
      if (w[1] < w[0]) r.fail("hi must not be below lo, got " + brief_json(r.raw("window")), "window");
      // The preset's [0, 1] stretched over its own window, in data values.
      for (TfPoint& p : points) p.s = w[0] + p.s * (w[1] - w[0]);
      points = place(points);
    }
  } else {
    std::filesystem::path file = r.string("paraview");
    if (file.is_relative()) file = base_dir / file;
    std::optional<std::string> name;
    if (r.has("name")) name = r.string("name");
    const bool rescale = r.has("rescale") && r.boolean("rescale");
    ParaviewMap map;
    try {
      map = read_paraview_map(file, name);
    } catch (const Error& e) {
      r.fail(e.what(), "paraview");
    }
    if (rescale) {
      // As ParaView applies a preset: its x range stretched over the window.
      const double x0 = map.points.front().s, x1 = map.points.back().s;
      for (TfPoint& p : map.points) p.s = x1 > x0 ? std::clamp((p.s - x0) / (x1 - x0), 0.0, 1.0) : 0.0;
      points = std::move(map.points);
    } else {
      points = place(map.points);
    }
  }
  if (points.size() > kMaxTfPoints)
    r.fail(std::to_string(points.size()) + " control points (at most " + std::to_string(kMaxTfPoints) + ")");
  r.finish();
  return TransferFunction(std::move(points));
}

// contract §3 and §14: whatever the object leaves out is framed once the image size is known.
CameraRequest parse_camera(ObjectReader r) {
  CameraRequest c;
  c.projection = r.has("projection")
                     ? r.choice<Camera::Projection>("projection", {{"perspective", Camera::Projection::Perspective},
                                                                   {"orthographic", Camera::Projection::Orthographic}})
                     : Camera::Projection::Perspective;
  if (r.has("eye")) c.eye = vec3(r.numbers<3>("eye", -kHuge, kHuge));
  if (r.has("target")) c.target = vec3(r.numbers<3>("target", -kHuge, kHuge));
  if (r.has("up")) c.up = vec3(r.numbers<3>("up", -kHuge, kHuge));
  if (r.has("fov_y")) {
    c.fov_y = r.number("fov_y", 0, 180);
    if (c.fov_y <= 0 || c.fov_y >= 180) r.fail("must lie strictly between 0 and 180 degrees", "fov_y");
  }
  if (r.has("height")) {
    c.height = r.number("height", 0, kHuge);
    if (*c.height <= 0) r.fail("must be positive", "height");
  }
  if (c.eye && c.target && *c.eye == *c.target) r.fail("eye and target coincide");
  Framing& f = c.framing;
  if (r.has("view")) {
    f.view = r.string("view");
    if (!find_view(f.view)) r.fail("unknown view \"" + f.view + "\" (one of: " + view_names() + ")", "view");
  }
  // Angles: any finite number of degrees (the JSON reader refuses NaN and infinities).
  f.azimuth = r.number("azimuth", -kHuge, kHuge, f.azimuth);
  f.elevation = r.number("elevation", -90, 90, f.elevation);
  f.roll = r.number("roll", -kHuge, kHuge, f.roll);
  if (r.has("zoom")) {
    f.zoom = r.number("zoom", 0, kHuge);
    if (f.zoom <= 0) r.fail("must be greater than 0, got " + brief_json(r.raw("zoom")), "zoom");
  }
  if (r.has("margin")) {
    f.margin = r.number("margin", 0, 1);
    if (f.margin >= 1) r.fail("must lie in [0, 1) (the fraction of the half-image left free), got 1", "margin");
  }
  if (r.has("fit"))
    f.fit = r.choice<Framing::Fit>("fit", {{"box", Framing::Fit::Box}, {"sphere", Framing::Fit::Sphere}});
  r.finish();
  return c;
}

ImageSpec parse_image(ObjectReader r) {
  ImageSpec im;
  im.width = int(r.integer("width", 1, 65536));
  im.height = int(r.integer("height", 1, 65536));
  if (r.has("background")) im.background = r.numbers<3>("background", 0, 1);
  r.finish();
  return im;
}

RenderSettings parse_render(ObjectReader r) {
  RenderSettings s;
  if (r.has("step")) {
    s.step = r.number("step", 0, 1e6);
    if (s.step <= 0) r.fail("must be positive", "step");
  }
  s.tau = r.number("tau", 0, 1, s.tau);
  if (r.has("tau") && s.tau <= 0) r.fail("must lie in (0, 1]", "tau");
  if (r.has("interpolation"))
    s.interpolation = r.choice<Interpolation>("interpolation", {{"trilinear", Interpolation::Trilinear},
                                                                {"trilinear-hw", Interpolation::TrilinearHardware},
                                                                {"nearest", Interpolation::Nearest}});
  if (r.has("tile_format"))
    s.tile_format = r.choice<TileFormat>(
        "tile_format",
        {{"rgba32f", TileFormat::RGBA32F}, {"rgba16f", TileFormat::RGBA16F}, {"rgba8", TileFormat::RGBA8}});
  if (r.has("brick_size")) s.brick_size = r.integer("brick_size", 1, 1 << 20);
  if (r.has("reference_distance")) {
    s.reference_distance = r.number("reference_distance", 0, 1e6);
    if (s.reference_distance <= 0) r.fail("must be positive", "reference_distance");
  }
  if (r.has("skip_empty")) s.skip_empty = r.boolean("skip_empty");
  if (r.has("skip_opaque")) s.skip_opaque = r.boolean("skip_opaque");
  if (r.has("pass_alpha")) s.pass_alpha = r.boolean("pass_alpha");
  if (r.has("skip_macrocells")) s.skip_macrocells = r.boolean("skip_macrocells");
  if (r.has("preintegrated")) s.preintegrated = r.boolean("preintegrated");
  if (r.has("preintegration_table")) s.preintegration_table = int(r.integer("preintegration_table", 2, 4096));
  if (r.has("jitter")) s.jitter = r.boolean("jitter");
  if (r.has("jitter_seed")) s.jitter_seed = std::uint32_t(r.integer("jitter_seed", 0, 0xFFFFFFFFll));
  // contract §13; 30 levels halve any axis of at most 2^31 points down to 2.
  if (r.has("lod_max_level")) s.lod_max_level = int(r.integer("lod_max_level", 0, 30));
  if (r.has("lod_pixel_ratio")) {
    s.lod_pixel_ratio = r.number("lod_pixel_ratio", 0, 1e6);
    if (s.lod_pixel_ratio <= 0) r.fail("must be positive", "lod_pixel_ratio");
  }
  r.finish();
  return s;
}

// contract §10: weights in [0, 1e3], shininess in [1, 1e4].
ShadingSettings parse_shading(ObjectReader r) {
  ShadingSettings s;
  if (r.has("enabled")) s.enabled = r.boolean("enabled");
  s.ambient = r.number("ambient", 0, 1e3, s.ambient);
  s.diffuse = r.number("diffuse", 0, 1e3, s.diffuse);
  s.specular = r.number("specular", 0, 1e3, s.specular);
  s.shininess = r.number("shininess", 1, 1e4, s.shininess);
  r.finish();
  return s;
}

// contract §16: keyframes of camera and transfer function, in the scene's own terms; each
// keyframe camera is framed (§14) as the scene's would be, with the final image size.
Animation parse_animation(ObjectReader r, const Scene& scene, const std::filesystem::path& base_dir,
                          const std::string& source) {
  Animation an;
  const json& list = r.raw("keyframes");
  if (!list.is_array() || list.empty()) r.fail("must be a non-empty array of keyframes", "keyframes");
  if (list.size() > 10000) r.fail("more than 10000 keyframes", "keyframes");
  for (std::size_t i = 0; i < list.size(); ++i) {
    const std::string where = r.key_path("keyframes[" + std::to_string(i) + "]");
    ObjectReader k(list[i], where, source);
    Keyframe key;
    key.time = k.number("time", -kHuge, kHuge);
    if (!an.keyframes.empty() && !(key.time > an.keyframes.back().time))
      k.fail(brief_json(json(key.time)) + " is not after keyframes[" + std::to_string(i - 1) + "].time " +
                 brief_json(json(an.keyframes.back().time)) + " (keyframes must be in time order)",
             "time");
    if (k.has("camera")) {
      const CameraRequest c = parse_camera(k.object("camera"));
      try {
        key.camera = resolve_camera(c, needs_framing(c) ? world_domain_box(read_volume_info(scene.volume)) : WorldBox{},
                                    scene.image.width, scene.image.height);
      } catch (const Error& e) {
        throw Error(source + ": " + where + ".camera: " + e.what());
      }
      key.has_camera = true;
    }
    if (k.has("transfer_function")) {
      std::optional<std::array<double, 2>> window = scene.window;
      std::optional<HistogramTf> auto_tf;
      const TransferFunction tf = parse_transfer_function(k.object("transfer_function"), base_dir, window, auto_tf);
      if (auto_tf) k.fail("\"auto\" is for the scene's own transfer function, not a keyframe's", "transfer_function");
      if (window != scene.window)
        k.fail("points in data values need the scene's own \"window\" (one window for the whole animation)",
               "transfer_function");
      key.points = tf.points();
    }
    k.finish();
    an.keyframes.push_back(std::move(key));
  }
  const bool any_tf =
      std::any_of(an.keyframes.begin(), an.keyframes.end(), [](const Keyframe& k) { return bool(k.points); });
  if (any_tf && !an.keyframes.front().points)
    r.fail("a keyframe has a transfer_function, so the first must have one too (it is what the others blend from)",
           "keyframes[0].transfer_function");
  const double span = an.keyframes.back().time - an.keyframes.front().time;
  if (r.has("frames")) {
    an.frames = int(r.integer("frames", 1, 100000));
  } else {
    const double n = std::round(span * 24) + 1;  // 24 frames a unit of time
    if (n > 100000) r.fail("more than 100000 frames at 24 a unit of time: give \"frames\"", "frames");
    an.frames = int(n);
  }
  r.finish();
  return an;
}

}  // namespace

Scene parse_scene(const json& doc, const std::string& source, const std::filesystem::path& base_dir) {
  ObjectReader r(doc, "", source);
  Scene scene;
  scene.volume = parse_volume(r.object("volume"), base_dir);
  if (r.has("window")) {
    const auto w = r.numbers<2>("window", -kHuge, kHuge);
    if (w[1] < w[0]) r.fail("hi must not be below lo, got " + brief_json(r.raw("window")), "window");
    scene.window = w;
  }
  // contract §2.1: without one, the transfer function comes from the volume's histogram.
  scene.transfer_function =
      r.has("transfer_function")
          ? parse_transfer_function(r.object("transfer_function"), base_dir, scene.window, scene.histogram_tf)
          : parse_transfer_function(ObjectReader(json{{"auto", "grey"}}, "transfer_function", source), base_dir,
                                    scene.window, scene.histogram_tf);
  const CameraRequest camera =
      r.has("camera") ? parse_camera(r.object("camera")) : parse_camera(ObjectReader(json::object(), "camera", source));
  scene.image = parse_image(r.object("image"));
  // Framed here, at load time, with the final image's aspect (contract §14); a camera that gives
  // eye, target (and an orthographic height) reads no volume header.
  try {
    if (needs_framing(camera)) {
      scene.camera = resolve_camera(camera, world_domain_box(read_volume_info(scene.volume)), scene.image.width,
                                    scene.image.height);
      scene.framing = camera.framing;
    } else {
      scene.camera = resolve_camera(camera, WorldBox{}, scene.image.width, scene.image.height);
    }
  } catch (const Error& e) {
    throw Error(source + ": " + e.what());
  }
  if (r.has("render")) scene.render = parse_render(r.object("render"));
  if (r.has("shading")) scene.shading = parse_shading(r.object("shading"));
  if (r.has("animation")) scene.animation = parse_animation(r.object("animation"), scene, base_dir, source);
  r.finish();
  return scene;
}

void apply_override(json& doc, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0) throw Error("--set " + assignment + ": expected path.to.key=JSON");
  const std::string path = assignment.substr(0, eq), text = assignment.substr(eq + 1);
  json value = parse_json_or_discarded(text);
  if (value.is_discarded()) {
    // Deep or huge text is refused, not taken as a string.
    if (text.size() > kMaxJsonBytes || text.find_first_of("[{") != std::string::npos)
      parse_json_input(text, "--set " + path);
    value = text;
  }
  json* node = &doc;
  std::size_t start = 0;
  while (true) {
    const auto dot = path.find('.', start);
    const std::string key = path.substr(start, dot == std::string::npos ? std::string::npos : dot - start);
    if (key.empty()) throw Error("--set " + assignment + ": empty key in \"" + path + "\"");
    if (!node->is_object())
      throw Error("--set " + assignment + ": \"" + path.substr(0, start ? start - 1 : 0) + "\" is not an object");
    if (dot == std::string::npos) {
      (*node)[key] = value;
      return;
    }
    node = &(*node)[key];
    if (node->is_null()) *node = json::object();
    start = dot + 1;
  }
}

Scene load_scene(const std::filesystem::path& file, std::span<const std::string> overrides) {
  if (!std::filesystem::is_regular_file(file)) throw Error(file.string() + ": cannot open scene file");
  json doc = read_json_file(file.string());
  for (const auto& o : overrides) apply_override(doc, o);
  return parse_scene(doc, file.string(), std::filesystem::absolute(file).parent_path());
}

}  // namespace bc
