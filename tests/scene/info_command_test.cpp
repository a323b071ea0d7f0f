// The `brickcast info` and `tf export` commands and the framed camera in --stats, run as a user
// runs them: the binary on a small NRRD written here.
#include <gtest/gtest.h>

#include <array>
#include <cstdio>
#include <fstream>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "host/io/private_dir.h"
#include "host/scene/scene_parser.h"
#include "host/scene/tf_sources.h"
#include "tests/run_command.h"

namespace bc {
namespace {

using nlohmann::json;
namespace fs = std::filesystem;

// 21 x 9 x 9 uint16, little endian, LPS: 0 for x < 12, else 100 x (up to 2000). At brick size 4
// the bricks of cells x in [0, 8) read only zeros: 2 x 2 x 2 of the 5 x 2 x 2 are empty under the
// grey ramp (no opacity below a tenth of the window).
fs::path write_volume(const fs::path& dir) {
  const fs::path p = dir / "step.nrrd";
  std::ofstream out(p, std::ios::binary);
  out << "NRRD0004\ntype: uint16\ndimension: 3\nspace: left-posterior-superior\nsizes: 21 9 9\n"
         "space directions: (1,0,0) (0,2,0) (0,0,3)\nspace origin: (1,-2,3.5)\nkinds: domain domain domain\n"
         "endian: little\nencoding: raw\n\n";
  for (int z = 0; z < 9; ++z)
    for (int y = 0; y < 9; ++y)
      for (int x = 0; x < 21; ++x) {
        const std::uint16_t v = x >= 12 ? std::uint16_t(100 * x) : 0;
        const unsigned char bytes[2] = {static_cast<unsigned char>(v & 0xff), static_cast<unsigned char>(v >> 8)};
        out.write(reinterpret_cast<const char*>(bytes), 2);
      }
  return p;
}

using CliRun = test::CommandRun;

// The binary with its caches kept inside `dir`.
CliRun run(const fs::path& dir, const std::string& args) {
  return test::run_command("XDG_CACHE_HOME='" + (dir / "cache").string() + "' " BRICKCAST_EXE " " + args);
}

TEST(InfoCommand, JsonReportsHeaderValuesBricksAndCaches) {
  const PrivateDir dir("brickcast-info");
  const fs::path vol = write_volume(dir.path());
  const CliRun first = run(dir.path(), "info " + vol.string() + " --json --bins 8 --set render.brick_size=4");
  ASSERT_EQ(first.status, 0) << first.out;
  const json r = json::parse(first.out);
  EXPECT_EQ(r["volume"]["dims"], json({21, 9, 9}));
  EXPECT_EQ(r["volume"]["type"], "uint16");
  EXPECT_EQ(r["volume"]["byte_order"], "little");
  EXPECT_EQ(r["volume"]["format"], "NRRD");
  EXPECT_EQ(r["volume"]["spacing"], json({1.0, 2.0, 3.0}));
  EXPECT_EQ(r["volume"]["origin"], json({1.0, -2.0, 3.5}));
  EXPECT_EQ(r["volume"]["orientation"], "LPS");
  EXPECT_EQ(r["values"]["min"], 0.0);
  EXPECT_EQ(r["values"]["max"], 2000.0);
  EXPECT_EQ(r["window"]["lo"], 0.0);
  EXPECT_EQ(r["window"]["hi"], 2000.0);
  EXPECT_EQ(r["histogram"]["counts"].size(), 8u);
  EXPECT_EQ(r["bricks"]["total"], 20);
  EXPECT_EQ(r["bricks"]["counts"], json({5, 2, 2}));
  EXPECT_EQ(r["bricks"]["empty_under_transfer_function"], 8);
  EXPECT_TRUE(r["cache"]["brick_ranges"].is_null());  // none before this first run
  EXPECT_TRUE(r["cache"]["decoded_copy"].is_null());  // raw data is read in place
  EXPECT_EQ(r["memory"]["volume_bytes"], 21 * 9 * 9 * 2);
  EXPECT_GT(r["frame"]["samples_in_volume"].get<double>(), 0);
  EXPECT_EQ(r["frame"]["view"], "iso");
  // The first run kept the ranges; the second finds them.
  const CliRun second = run(dir.path(), "info " + vol.string() + " --json --set render.brick_size=4");
  ASSERT_EQ(second.status, 0) << second.out;
  EXPECT_FALSE(json::parse(second.out)["cache"]["brick_ranges"].is_null());
  // A transfer function that makes the zeros visible leaves no brick empty.
  const CliRun all = run(dir.path(), "info " + vol.string() +
                                         " --json --set render.brick_size=4 --set "
                                         "'transfer_function={\"points\": [[0, 1, 1, 1, 0.5], [1, 1, 1, 1, 0.5]]}'");
  ASSERT_EQ(all.status, 0) << all.out;
  EXPECT_EQ(json::parse(all.out)["bricks"]["empty_under_transfer_function"], 0);
  // The text form says the same.
  const CliRun text = run(dir.path(), "info " + vol.string() + " --set render.brick_size=4");
  ASSERT_EQ(text.status, 0) << text.out;
  EXPECT_NE(text.out.find("bricks      20 (5 x 2 x 2 of 4 cells), 8 empty under the transfer function"),
            std::string::npos)
      << text.out;
}

TEST(InfoCommand, AMissingFileIsAnErrorNamingIt) {
  const PrivateDir dir("brickcast-info");
  const CliRun r = run(dir.path(), "info " + (dir / "nope.nrrd").string());
  EXPECT_EQ(r.status, 1) << "a clear error, not a crash";
  EXPECT_NE(r.out.find("nope.nrrd"), std::string::npos) << r.out;
}

TEST(TfExport, ExportThenReadGivesTheScenePoints) {
  const PrivateDir dir("brickcast-info");
  const fs::path vol = write_volume(dir.path());
  const CliRun r = run(dir.path(), "tf export " + vol.string() + " --set 'transfer_function={\"preset\": \"mr\"}' -o " +
                                       (dir / "mr.json").string());
  ASSERT_EQ(r.status, 0) << r.out;
  // In data values over the volume's window [0, 2000]: read back with no window, it sets that window.
  json doc = json::parse(R"({"volume": {"procedural": "marschner-lobb", "dims": [9, 9, 9]},
                              "camera": {"eye": [30, 30, 30], "target": [4, 4, 4]},
                              "image": {"width": 8, "height": 8}})");
  doc["transfer_function"] = {{"paraview", "mr.json"}};
  const Scene s = parse_scene(doc, "scene.json", dir.path());
  EXPECT_EQ(*s.window, (std::array<double, 2>{0, 2000}));
  const auto& want = find_tf_preset("mr")->points;
  ASSERT_EQ(s.transfer_function.points().size(), want.size());
  for (std::size_t i = 0; i < want.size(); ++i) {
    EXPECT_NEAR(s.transfer_function.points()[i].s, want[i].s, 1e-12);
    EXPECT_EQ(s.transfer_function.points()[i].r, want[i].r);
    EXPECT_EQ(s.transfer_function.points()[i].a, want[i].a);
  }
  // Nothing is written for a bad scene.
  const CliRun bad =
      run(dir.path(), "tf export " + vol.string() + " --set 'transfer_function={\"preset\": \"nope\"}' -o " +
                          (dir / "bad.json").string());
  EXPECT_EQ(bad.status, 1);
  EXPECT_NE(bad.out.find("unknown preset \"nope\""), std::string::npos) << bad.out;
  EXPECT_FALSE(fs::exists(dir / "bad.json"));
}

TEST(RenderStats, AFramedCameraIsReportedSoItCanBePinned) {
  const PrivateDir dir("brickcast-info");
  const fs::path vol = write_volume(dir.path());
  const fs::path stats = dir / "s.json";
  const CliRun r =
      run(dir.path(), "render " + vol.string() +
                          " --renderer cpu -o '' --set image.width=24 --set image.height=16 --stats " + stats.string());
  ASSERT_EQ(r.status, 0) << r.out;
  std::ifstream in(stats);
  const json s = json::parse(in);
  EXPECT_EQ(s["framing"]["view"], "iso");
  EXPECT_EQ(s["camera"]["target"], json({11.0, 6.0, 15.5}));  // the centre of D: origin + (20, 8, 8) * spacing / 2
  EXPECT_EQ(s["camera"]["eye"].size(), 3u);
  EXPECT_EQ(s["camera"]["up"].size(), 3u);
}

}  // namespace
}  // namespace bc
