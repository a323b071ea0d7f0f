// What a viewer page may send (host/serve/page_messages.h), taken as ViewSession::receive takes
// it: parsed, an edit merged into a scene document and parsed as a scene, its frame checked
// against contract §15. Every refusal must be a bc::Error (the page is shown its message); any
// other exception escaping, a crash or a runaway allocation is a finding.
#include <string_view>

#include <nlohmann/json.hpp>

#include "host/error.h"
#include "host/render/frame_setup.h"
#include "host/scene/scene_parser.h"
#include "host/serve/page_messages.h"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const nlohmann::json document = nlohmann::json::parse(R"({
    "volume": {"procedural": "marschner-lobb", "dims": [41, 41, 41], "type": "uint8"},
    "transfer_function": {"points": [[0, 0, 0, 0, 0], [1, 1, 1, 1, 0.5]]},
    "camera": {"projection": "perspective", "eye": [100, -60, 80], "target": [20, 20, 20], "up": [0, 0, 1], "fov_y": 30},
    "image": {"width": 64, "height": 48},
    "render": {"step": 0.5, "brick_size": 16}
  })");
  static const bc::VolumeInfo info = [] {
    bc::VolumeInfo i;
    i.dims = {41, 41, 41};
    return i;
  }();
  std::optional<std::int64_t> id;
  try {
    const bc::PageMessage m = bc::parse_page_message(std::string_view(reinterpret_cast<const char*>(data), size), id);
    if (const auto* e = std::get_if<bc::EditRequest>(&m.request)) {
      const bc::Scene scene = bc::parse_scene(bc::merge_scene_edit(document, e->set), "edit", "/");
      const bc::ValueRange window =
          scene.window ? bc::ValueRange{(*scene.window)[0], (*scene.window)[1]} : bc::ValueRange{0, 255};
      (void)bc::FrameSetup(scene, info, window);
    }
  } catch (const bc::Error&) {
  }
  return 0;
}
