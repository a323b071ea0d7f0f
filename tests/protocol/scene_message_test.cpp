// The scene and frame terms as they travel: what the manager writes, the agent reads back
// unchanged, for every scene key.
#include <gtest/gtest.h>

#include "host/error.h"
#include "host/protocol/scene_message.h"
#include "host/scene/scene_parser.h"

namespace bc {
namespace {

using nlohmann::json;

// Every documented key, each at a value other than its default.
json every_key() {
  return json::parse(R"({
    "volume": {"raw": "/data/v.raw", "dims": [5, 6, 7], "type": "int16", "endian": "big", "header_bytes": 12,
               "spacing": [0.5, 1.5, 2.0], "origin": [-1, 2, 3]},
    "window": [-3, 900],
    "transfer_function": {"points": [[0, 0.1, 0.2, 0.3, 0.0], [0.5, 1, 0.5, 0, 0.4], [1, 1, 1, 1, 0.9]]},
    "camera": {"projection": "orthographic", "eye": [10, -20, 30], "target": [1, 2, 3], "up": [0, 1, 0],
               "fov_y": 45, "height": 17},
    "image": {"width": 33, "height": 21, "background": [0.1, 0.2, 0.3]},
    "render": {"step": 0.75, "tau": 0.9, "interpolation": "nearest", "tile_format": "rgba16f", "brick_size": 16,
               "reference_distance": 2, "skip_empty": false, "skip_opaque": false, "pass_alpha": false, "skip_macrocells": false,
               "preintegrated": true, "preintegration_table": 64, "jitter": true, "jitter_seed": 3000000000},
    "shading": {"enabled": true, "ambient": 0.1, "diffuse": 0.2, "specular": 0.4, "shininess": 8}
  })");
}

TEST(SceneMessage, EveryKeySurvivesParseWriteParse) {
  const Scene first = parse_scene(every_key(), "scene.json", "/");
  const json written = scene_document(first);
  const Scene second = parse_scene(written, "scene message", "/");
  EXPECT_EQ(scene_document(second), written);
  // And the written document holds the original's values, key by key.
  const json original = every_key();
  for (const auto& section : {"volume", "camera", "image", "render", "shading"})
    for (const auto& [key, value] : original[section].items()) {
      ASSERT_TRUE(written[section].contains(key)) << section << "." << key;
      EXPECT_EQ(written[section][key], value) << section << "." << key;
    }
  EXPECT_EQ(written["window"], original["window"]);
  EXPECT_EQ(written["transfer_function"], original["transfer_function"]);
}

TEST(SceneMessage, FileAndProceduralVolumesRoundTrip) {
  json doc = every_key();
  for (const json& volume : {json{{"file", "/data/head.nii.gz"}},
                             json{{"procedural", "shepp-logan"}, {"dims", {9, 9, 9}}, {"type", "uint8"}}}) {
    doc["volume"] = volume;
    const json written = scene_document(parse_scene(doc, "scene.json", "/"));
    EXPECT_EQ(written["volume"], volume);
  }
}

TEST(SceneMessage, FrameTermsRoundTripAndBadOnesAreNamed) {
  FrameTerms t;
  t.mode = BrickDataMode::Inline;
  t.window = {-2, 5};
  t.info.dims = {5, 6, 7};
  t.info.spacing = {0.5, 1, 2};
  t.info.origin = {1, 2, 3};
  t.info.type = VoxelType::UInt16;
  t.rows = Stripe{8, 4};
  const FrameTerms back = read_frame_terms(write_frame_terms(t));
  EXPECT_EQ(back.mode, t.mode);
  EXPECT_EQ(back.window.lo, -2);
  EXPECT_EQ(back.info.dims, t.info.dims);
  EXPECT_EQ(back.info.spacing, t.info.spacing);
  EXPECT_EQ(back.info.type, t.info.type);
  EXPECT_EQ(back.rows, t.rows);
  for (const auto& [path, value] : std::vector<std::pair<std::string, json>>{{"/data", "carrier pigeon"},
                                                                             {"/window/0", 1e300 * 1e300},
                                                                             {"/volume/dims/0", 1},
                                                                             {"/volume/spacing/1", 0},
                                                                             {"/volume/type", "float64"},
                                                                             {"/rows/1", 0}}) {
    json bad = write_frame_terms(t);
    bad[json::json_pointer(path)] = value;
    EXPECT_THROW(read_frame_terms(bad), Error) << path;
  }
}

}  // namespace
}  // namespace bc
