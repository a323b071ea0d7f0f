#pragma once
// What the viewer page may say (docs/viewer.md, "Page → server"), parsed as strictly as a
// protocol message: every page is a peer, and a hostile one changes nothing.
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>

#include <nlohmann/json.hpp>

namespace bc {

// The largest page message: a scene edit with contract §15's 4096 TF points fits easily.
constexpr std::size_t kMaxPageMessageBytes = std::size_t(1) << 20;

struct EditRequest {
  nlohmann::json set;  // a JSON merge patch of the scene document
};
struct QualityRequest {
  std::optional<double> psnr;  // empty: off
};
struct ResetViewRequest {};

struct PageMessage {
  std::variant<EditRequest, QualityRequest, ResetViewRequest> request;
};

// Throws bc::Error naming the key and value at fault. `id` (the page's number, echoed in the
// answer) is filled in before anything else is checked, so an error can still be answered to
// the message it concerns.
PageMessage parse_page_message(std::string_view text, std::optional<std::int64_t>& id);

// The scene document with `set` merged in (RFC 7386). Only the keys a view may change are
// allowed at its top: camera, transfer_function, window, render, shading. Throws bc::Error.
nlohmann::json merge_scene_edit(const nlohmann::json& document, const nlohmann::json& set);

}  // namespace bc
