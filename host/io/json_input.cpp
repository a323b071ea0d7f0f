#include "host/io/json_input.h"

#include <fstream>
#include <sstream>

#include "host/error.h"

namespace bc {

namespace {

// Depth of the deepest container, outside strings; -1 past the limit.
int nesting_depth(std::string_view text) {
  int depth = 0, deepest = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped)
        escaped = false;
      else if (c == '\\')
        escaped = true;
      else if (c == '"')
        in_string = false;
      continue;
    }
    if (c == '"')
      in_string = true;
    else if (c == '[' || c == '{') {
      if (++depth > kMaxJsonDepth) return -1;
      deepest = std::max(deepest, depth);
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
  return deepest;
}

}  // namespace

nlohmann::json parse_json_input(std::string_view text, const std::string& source) {
  if (text.size() > kMaxJsonBytes)
    throw Error(source + ": " + std::to_string(text.size()) + " bytes of JSON (at most " +
                std::to_string(kMaxJsonBytes) + ")");
  if (nesting_depth(text) < 0)
    throw Error(source + ": JSON nested deeper than " + std::to_string(kMaxJsonDepth) + " levels");
  nlohmann::json doc = nlohmann::json::parse(text, nullptr, false);
  if (doc.is_discarded()) throw Error(source + ": not valid JSON");
  return doc;
}

nlohmann::json parse_json_or_discarded(std::string_view text) {
  if (text.size() > kMaxJsonBytes || nesting_depth(text) < 0) return nlohmann::json(nlohmann::json::value_t::discarded);
  return nlohmann::json::parse(text, nullptr, false);
}

nlohmann::json read_json_file(const std::string& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw Error(file + ": cannot open");
  std::string text;
  char buffer[65536];
  while (in.read(buffer, sizeof buffer) || in.gcount() > 0) {
    text.append(buffer, std::size_t(in.gcount()));
    if (text.size() > kMaxJsonBytes)
      throw Error(file + ": larger than " + std::to_string(kMaxJsonBytes >> 20) + " MiB: not a brickcast JSON file");
  }
  return parse_json_input(text, file);
}

std::string brief_json(const nlohmann::json& value) {
  std::string s;
  if (value.is_array()) {
    // Short flat arrays read best as themselves ([1, 2, 3]); anything else by its size.
    bool flat = value.size() <= 8;
    for (const auto& e : value) flat = flat && e.is_primitive();
    s = flat ? value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace)
             : "an array of " + std::to_string(value.size()) + " elements";
  } else if (value.is_object()) {
    s = "an object of " + std::to_string(value.size()) + " keys";
  } else {
    // A string from outside may hold invalid UTF-8: replaced, not thrown about.
    s = value.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
  }
  if (s.size() > 120) s = s.substr(0, 117) + "...";
  return s;
}

}  // namespace bc
