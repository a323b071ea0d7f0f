// Scene files as the CLI reads them: load_scene(file, overrides), the path of
// `brickcast render|manager|study SCENE --set key=JSON ...` (host/cli). Input: the scene file's
// text, then any number of NUL-separated --set assignments. Every refusal must be a bc::Error
// (its message names the file and key); any other exception escaping is a finding.
#include <string>
#include <string_view>
#include <vector>

#include "host/error.h"
#include "host/scene/scene_parser.h"
#include "tests/fuzz/fuzz_support.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view input(reinterpret_cast<const char*>(data), size);
  std::vector<std::string> overrides;
  std::size_t end = input.find('\0');
  const std::string_view scene_text = input.substr(0, end);
  while (end != std::string_view::npos && overrides.size() < 16) {
    const std::size_t next = input.find('\0', end + 1);
    overrides.emplace_back(
        input.substr(end + 1, next == std::string_view::npos ? std::string_view::npos : next - end - 1));
    end = next;
  }
  static const std::filesystem::path file = bc::fuzz::scratch_dir() / "scene.json";
  bc::fuzz::write_file(file, scene_text);
  try {
    const bc::Scene scene = bc::load_scene(file, overrides);
    (void)scene;
  } catch (const bc::Error&) {
  }
  return 0;
}
