#include "host/scene/tf_sources.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/io/json_input.h"

namespace bc {

using nlohmann::json;

namespace {

// contract §15: a frame takes at most 4096 control points; a file's list is held to that too.
constexpr std::size_t kMaxPoints = 4096;

// Colour maps with the grey preset's opacity: nothing below a tenth of the window (background
// and noise), then a ramp to 0.05 per reference slab at the top, so a whole volume stays visible.
std::vector<TfPoint> with_ramp(std::initializer_list<std::array<double, 4>> colours) {
  std::vector<TfPoint> out;
  const TransferFunction opacity({{0, 0, 0, 0, 0}, {0.1, 0, 0, 0, 0}, {1, 0, 0, 0, 0.05}});
  std::vector<double> knots;
  for (const auto& c : colours) knots.push_back(c[0]);
  if (std::find(knots.begin(), knots.end(), 0.1) == knots.end()) knots.push_back(0.1);
  std::sort(knots.begin(), knots.end());
  std::vector<TfPoint> rgb;
  for (const auto& c : colours) rgb.push_back({c[0], c[1], c[2], c[3], 0});
  const TransferFunction colour(rgb);
  for (double s : knots) {
    const auto c = colour.evaluate(s);
    out.push_back({s, c[0], c[1], c[2], opacity.evaluate(s)[3]});
  }
  return out;
}

const std::vector<TfPreset>& presets() {
  static const std::vector<TfPreset> all{
      {"grey",
       "a grey ramp: transparent below 10 % of the window, then brighter and denser to the top",
       {{0, 0, 0, 0, 0}, {0.1, 0, 0, 0, 0}, {1, 1, 1, 1, 0.05}}},
      // After 3D Slicer's CT-Bone, placed over the window [-1000, 2000] HU (HU -16 at 0.328,
      // 641 at 0.547): give that window for CT in Hounsfield units.
      {"ct-bone",
       "CT bone and soft tissue (after 3D Slicer's CT-Bone), made for window [-1000, 2000] HU",
       {{0, 0, 0, 0, 0},
        {0.328, 0.729412, 0.254902, 0.301961, 0},
        {0.547, 0.905882, 0.815686, 0.552941, 0.715686},
        {1, 1, 1, 1, 0.705882}}},
      // After 3D Slicer's MR-Default over [0, 1024]: skin and tissue surfaces of a T1 head.
      {"mr",
       "MR (after 3D Slicer's MR-Default): dark red to cream to white, surfaces above 4 % of the window",
       {{0, 0, 0, 0, 0},
        {0.0195, 0.168627, 0, 0, 0},
        {0.039, 0.403922, 0.145098, 0.0784314, 0.15},
        {0.117, 0.780392, 0.607843, 0.380392, 0.3},
        {0.215, 0.847059, 0.835294, 0.788235, 0.375},
        {1, 1, 1, 1, 0.5}}},
      // matplotlib's viridis at tenths of its range (RGB between them).
      {"viridis", "viridis (matplotlib) colours with the grey ramp's opacity",
       with_ramp({{0.0, 0.267004, 0.004874, 0.329415},
                  {0.1, 0.282623, 0.140926, 0.457517},
                  {0.2, 0.253935, 0.265254, 0.529983},
                  {0.3, 0.206756, 0.371758, 0.553117},
                  {0.4, 0.163625, 0.471133, 0.558148},
                  {0.5, 0.127568, 0.566949, 0.550556},
                  {0.6, 0.134692, 0.658636, 0.517649},
                  {0.7, 0.266941, 0.748751, 0.440573},
                  {0.8, 0.477504, 0.821444, 0.318195},
                  {0.9, 0.741388, 0.873449, 0.149561},
                  {1.0, 0.993248, 0.906157, 0.143936}})},
      // Moreland's diverging cool-to-warm (ParaView's default map), its Msh interpolation
      // sampled at sixteenths so that RGB interpolation between the samples stays within ~1 %.
      {"cool-to-warm", "Moreland's cool-to-warm diverging map (ParaView's default) with the grey ramp's opacity",
       with_ramp({{0.0000, 0.230033, 0.298999, 0.754002},
                  {0.0625, 0.304189, 0.406783, 0.845198},
                  {0.1250, 0.383382, 0.509628, 0.917551},
                  {0.1875, 0.467041, 0.604729, 0.968249},
                  {0.2500, 0.553295, 0.689052, 0.995412},
                  {0.3125, 0.639456, 0.759682, 0.998143},
                  {0.3750, 0.722389, 0.813999, 0.976535},
                  {0.4375, 0.798791, 0.849807, 0.931630},
                  {0.5000, 0.865390, 0.865419, 0.865326},
                  {0.5625, 0.924216, 0.827434, 0.774535},
                  {0.6250, 0.959016, 0.769862, 0.678103},
                  {0.6875, 0.970175, 0.694406, 0.579504},
                  {0.7500, 0.958270, 0.603021, 0.481899},
                  {0.8125, 0.924245, 0.497519, 0.388048},
                  {0.8750, 0.869509, 0.378546, 0.300265},
                  {0.9375, 0.795962, 0.241539, 0.220415},
                  {1.0000, 0.705998, 0.016126, 0.150001}})},
  };
  return all;
}

// A number for a message, as a person writes it: 0, 0.3, 1e+06.
std::string number_text(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.10g", v == 0 ? 0.0 : v);
  return buf;
}

// One list of ParaView's flat arrays: `stride` numbers a point, at most kMaxPoints points.
const json& flat_list(const json& map, const char* key, std::size_t stride, const std::string& where) {
  const json& v = map.at(key);
  if (!v.is_array() || v.empty() || v.size() % stride != 0)
    throw Error(where + key + ": must be a non-empty list of " + std::to_string(stride) + " numbers a point, got " +
                brief_json(v));
  if (v.size() / stride > kMaxPoints)
    throw Error(where + key + ": " + std::to_string(v.size() / stride) + " points (at most " +
                std::to_string(kMaxPoints) + ")");
  for (std::size_t i = 0; i < v.size(); ++i)
    if (!v[i].is_number() || !std::isfinite(v[i].get<double>()))
      throw Error(where + key + "[" + std::to_string(i) + "]: must be a finite number, got " + brief_json(v[i]));
  return v;
}

// x ascending, as ParaView keeps it; `strict` where a repeated x cannot be told apart.
void check_order(const std::vector<TfPoint>& p, const char* key, bool strict, const std::string& where) {
  for (std::size_t i = 1; i < p.size(); ++i)
    if (p[i].s < p[i - 1].s || (strict && p[i].s == p[i - 1].s))
      throw Error(where + key + ": point " + std::to_string(i) + " has x " + number_text(p[i].s) +
                  (p[i].s == p[i - 1].s ? ", the same as the point before: a step is read only where RGBPoints and "
                                          "Points share every x"
                                        : " after " + number_text(p[i - 1].s) + ": x must not decrease"));
}

}  // namespace

std::span<const TfPreset> tf_presets() { return presets(); }

const TfPreset* find_tf_preset(std::string_view name) {
  for (const TfPreset& p : presets())
    if (name == p.name) return &p;
  return nullptr;
}

std::string tf_preset_names() {
  std::string out;
  for (const TfPreset& p : presets()) {
    if (!out.empty()) out += ", ";
    out += p.name;
  }
  return out;
}

std::vector<TfPoint> points_over_window(const std::vector<TfPoint>& data, double lo, double hi) {
  if (data.empty()) return {};
  const TransferFunction map(data);  // evaluated in data values: the same right-continuous rule
  auto at = [&](double x, double s) {
    const auto v = map.evaluate(x);
    return TfPoint{s, v[0], v[1], v[2], v[3]};
  };
  // contract §1: a window of no width gives s = 0 below lo and 1 from lo on; both take lo's value.
  if (!(hi > lo)) return {at(lo, 0), at(lo, 1)};
  std::vector<TfPoint> out;
  for (const TfPoint& p : data) {
    if (p.s < lo || p.s > hi) continue;
    TfPoint q = p;
    q.s = std::clamp((p.s - lo) / (hi - lo), 0.0, 1.0);
    out.push_back(q);
  }
  if (out.empty() || out.front().s > 0) out.insert(out.begin(), at(lo, 0));
  if (out.back().s < 1) out.push_back(at(hi, 1));
  return out;
}

ParaviewMap read_paraview_map(const std::filesystem::path& file, const std::optional<std::string>& name) {
  const std::string src = file.string();
  if (!std::filesystem::is_regular_file(file)) throw Error(src + ": cannot open the ParaView colour map");
  const json doc = read_json_file(src);
  std::vector<const json*> maps;
  if (doc.is_array()) {
    for (std::size_t i = 0; i < doc.size(); ++i) {
      if (!doc[i].is_object())
        throw Error(src + ": entry " + std::to_string(i) + " is not a colour map object, got " + brief_json(doc[i]));
      maps.push_back(&doc[i]);
    }
  } else if (doc.is_object()) {
    maps.push_back(&doc);
  } else {
    throw Error(src + ": not a ParaView colour map (expected a list of maps or one map), got " + brief_json(doc));
  }
  if (maps.empty()) throw Error(src + ": holds no colour map");
  auto name_of = [&](std::size_t i) {
    const json& m = *maps[i];
    return m.contains("Name") && m["Name"].is_string() ? m["Name"].get<std::string>()
                                                       : "(unnamed " + std::to_string(i) + ")";
  };
  std::string names;
  for (std::size_t i = 0; i < maps.size(); ++i) {
    if (i) names += ", ";
    // Piecewise: GCC 12's -Wrestrict misfires on "\"" + string here.
    names += '"';
    names += name_of(i);
    names += '"';
  }
  std::size_t pick = 0;
  if (name) {
    pick = maps.size();
    for (std::size_t i = 0; i < maps.size(); ++i)
      if (name_of(i) == *name) pick = i;
    if (pick == maps.size()) throw Error(src + ": no map named \"" + *name + "\" (the file holds " + names + ")");
  } else if (maps.size() > 1) {
    throw Error(src + ": holds " + std::to_string(maps.size()) +
                " maps: pick one with transfer_function.name (one of " + names + ")");
  }
  const json& m = *maps[pick];
  ParaviewMap out{name_of(pick), {}};
  const std::string where = src + ": map \"" + out.name + "\": ";

  if (m.contains("ColorSpace")) {
    const json& cs = m["ColorSpace"];
    if (!cs.is_string() || cs.get<std::string>() != "RGB")
      throw Error(where + "ColorSpace " + brief_json(cs) +
                  " is refused: brickcast interpolates colours linearly in RGB (contract §2), so a Lab, Diverging, "
                  "HSV or Step map would look different here; save the map with ColorSpace \"RGB\" (resampled finer "
                  "where its colours curve)");
  }
  if (!m.contains("RGBPoints"))
    throw Error(where + "has no RGBPoints" +
                (m.contains("IndexedColors") ? " (an indexed, categorical map: not supported)" : std::string()));
  const json& rgb = flat_list(m, "RGBPoints", 4, where);
  std::vector<TfPoint> colour;
  for (std::size_t i = 0; i < rgb.size(); i += 4) {
    TfPoint p{rgb[i].get<double>(), rgb[i + 1].get<double>(), rgb[i + 2].get<double>(), rgb[i + 3].get<double>(), 0};
    for (double c : {p.r, p.g, p.b})
      if (c < 0 || c > 1)
        throw Error(where + "RGBPoints: point " + std::to_string(i / 4) +
                    " has a colour outside [0, 1]: " + number_text(c));
    colour.push_back(p);
  }
  std::vector<TfPoint> opacity;
  if (m.contains("Points")) {
    const json& pts = flat_list(m, "Points", 4, where);
    for (std::size_t i = 0; i < pts.size(); i += 4) {
      const double x = pts[i].get<double>(), y = pts[i + 1].get<double>();
      const double mid = pts[i + 2].get<double>(), sharp = pts[i + 3].get<double>();
      if (y < 0 || y > 1)
        throw Error(where + "Points: point " + std::to_string(i / 4) + " has opacity " + number_text(y) +
                    " outside [0, 1]");
      if (mid != 0.5 || sharp != 0)
        throw Error(where + "Points: point " + std::to_string(i / 4) + " has midpoint " + number_text(mid) +
                    " and sharpness " + number_text(sharp) +
                    ": only midpoint 0.5 and sharpness 0 (straight lines, contract §2) are read");
      opacity.push_back({x, 0, 0, 0, y});
    }
  } else {
    // No opacity in the file (most colour-map presets): the grey preset's ramp over its x range.
    const double x0 = colour.front().s, x1 = colour.back().s;
    opacity = {{x0, 0, 0, 0, 0}, {x0 + 0.1 * (x1 - x0), 0, 0, 0, 0}, {x1, 0, 0, 0, 0.05}};
  }
  const bool same_x =
      colour.size() == opacity.size() && std::equal(colour.begin(), colour.end(), opacity.begin(),
                                                    [](const TfPoint& a, const TfPoint& b) { return a.s == b.s; });
  check_order(colour, "RGBPoints", !same_x, where);
  check_order(opacity, "Points", !same_x, where);
  if (same_x) {
    // One list of knots (what `tf export` writes): taken as is, steps included.
    for (std::size_t i = 0; i < colour.size(); ++i) colour[i].a = opacity[i].a;
    out.points = std::move(colour);
    return out;
  }
  // Different knots: both functions at the union of their x, each held at its ends outside its own.
  const TransferFunction c(colour), a(opacity);
  std::vector<double> xs;
  for (const auto& p : colour) xs.push_back(p.s);
  for (const auto& p : opacity) xs.push_back(p.s);
  std::sort(xs.begin(), xs.end());
  xs.erase(std::unique(xs.begin(), xs.end()), xs.end());
  for (double x : xs) {
    const auto cv = c.evaluate(x);
    out.points.push_back({x, cv[0], cv[1], cv[2], a.evaluate(x)[3]});
  }
  return out;
}

std::string paraview_map_json(const std::vector<TfPoint>& data, const std::string& name) {
  json rgb = json::array(), opacity = json::array();
  for (const TfPoint& p : data) {
    for (double v : {p.s, p.r, p.g, p.b}) rgb.push_back(v);
    for (double v : {p.s, p.a, 0.5, 0.0}) opacity.push_back(v);
  }
  const json doc = json::array({{{"Name", name},
                                 {"Creator", "brickcast tf export"},
                                 {"ColorSpace", "RGB"},
                                 {"RGBPoints", rgb},
                                 {"Points", opacity}}});
  return doc.dump(2) + "\n";
}

}  // namespace bc
