#include "host/serve/page_messages.h"

#include <cmath>
#include <set>

#include "host/error.h"
#include "host/io/json_input.h"

namespace bc {

namespace {

const std::set<std::string>& editable_keys() {
  static const std::set<std::string> keys{"camera", "transfer_function", "window", "render", "shading"};
  return keys;
}

void only_keys(const nlohmann::json& m, std::initializer_list<const char*> keys, const std::string& type) {
  for (auto it = m.begin(); it != m.end(); ++it) {
    bool known = false;
    for (const char* k : keys) known = known || it.key() == k;
    if (!known) throw Error("page message \"" + type + "\": unknown key " + brief_json(it.key()));
  }
}

}  // namespace

PageMessage parse_page_message(std::string_view text, std::optional<std::int64_t>& id) {
  id.reset();
  if (text.size() > kMaxPageMessageBytes)
    throw Error("page message of " + std::to_string(text.size()) + " bytes: the limit is " +
                std::to_string(kMaxPageMessageBytes));
  const nlohmann::json m = parse_json_or_discarded(text);
  if (m.is_discarded()) throw Error("page message is not valid JSON (or nests deeper than 64 levels)");
  if (!m.is_object()) throw Error("page message must be a JSON object, got " + brief_json(m));
  if (m.contains("id")) {
    const auto& v = m["id"];
    if (!v.is_number_integer() || v.get<std::int64_t>() < 0 || v.get<std::int64_t>() > (std::int64_t(1) << 53))
      throw Error("page message: id must be an integer in 0 .. 2^53, got " + brief_json(v));
    id = v.get<std::int64_t>();
  }
  if (!m.contains("type") || !m["type"].is_string())
    throw Error("page message: \"type\" must be a string (edit, quality, reset_view), got " +
                (m.contains("type") ? brief_json(m["type"]) : std::string("nothing")));
  const std::string type = m["type"].get<std::string>();
  PageMessage out;
  if (type == "edit") {
    only_keys(m, {"type", "id", "set"}, type);
    if (!m.contains("set") || !m["set"].is_object())
      throw Error("page message \"edit\": \"set\" must be an object of scene keys");
    out.request = EditRequest{m["set"]};
  } else if (type == "quality") {
    only_keys(m, {"type", "id", "psnr"}, type);
    if (!m.contains("psnr")) throw Error("page message \"quality\": \"psnr\" is missing (a number of dB, or null)");
    QualityRequest q;
    const auto& v = m["psnr"];
    if (!v.is_null()) {
      if (!v.is_number() || !std::isfinite(v.get<double>()) || v.get<double>() <= 0 || v.get<double>() > 200)
        throw Error("page message \"quality\": psnr must be a number of dB in (0, 200] or null, got " + brief_json(v));
      q.psnr = v.get<double>();
    }
    out.request = q;
  } else if (type == "reset_view") {
    only_keys(m, {"type", "id"}, type);
    out.request = ResetViewRequest{};
  } else {
    throw Error("page message: unknown type " + brief_json(type) + " (edit, quality, reset_view)");
  }
  return out;
}

nlohmann::json merge_scene_edit(const nlohmann::json& document, const nlohmann::json& set) {
  for (auto it = set.begin(); it != set.end(); ++it)
    if (!editable_keys().count(it.key()))
      throw Error("edit: the key " + brief_json(it.key()) +
                  " cannot change in a session (camera, transfer_function, window, render, shading can)");
  nlohmann::json merged = document;
  merged.merge_patch(set);
  return merged;
}

}  // namespace bc
