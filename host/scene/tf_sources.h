#pragma once
// Where a scene's transfer function may come from besides its own points (contract §2): a
// built-in preset, or a ParaView colour-map JSON file (read and written). Both end as the
// contract's points over the window; a map given in data values is placed over the window here.
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "host/scene/transfer_function.h"

namespace bc {

// A built-in map: points over the window's [0, 1] fraction.
struct TfPreset {
  const char* name;
  const char* about;  // one line for README / --help
  std::vector<TfPoint> points;
};
std::span<const TfPreset> tf_presets();
const TfPreset* find_tf_preset(std::string_view name);
std::string tf_preset_names();  // "grey, ct-bone, mr, viridis, cool-to-warm"

// `data` holds points whose s is a data value (ascending); returns contract §2 points over the
// window [lo, hi] (s = (value - lo) / (hi - lo)): points inside the window kept, the map's values
// at lo and hi added where the window cuts it (outside its points the map holds its end values).
std::vector<TfPoint> points_over_window(const std::vector<TfPoint>& data, double lo, double hi);

// One map of a ParaView colour-map JSON file, points in the file's own x (data values).
struct ParaviewMap {
  std::string name;
  std::vector<TfPoint> points;
};

// Reads `file` (a list of maps, or one map) through the bounded JSON reader (host/io/json_input.h).
// `name` picks one when the file holds several. RGBPoints are required; Points (opacity: x, y,
// midpoint, sharpness) are optional, ColorSpace must be RGB (or absent), NanColor is ignored.
// Throws bc::Error naming the file, the key and the value at fault.
ParaviewMap read_paraview_map(const std::filesystem::path& file, const std::optional<std::string>& name);

// A ParaView colour-map JSON document (a list holding one map) with `data` points in data
// values: RGBPoints and Points at the same x, ColorSpace RGB.
std::string paraview_map_json(const std::vector<TfPoint>& data, const std::string& name);

}  // namespace bc
