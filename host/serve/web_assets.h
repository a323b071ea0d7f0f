#pragma once
// The viewer page (host/serve/web/), embedded in the binary at build time (cmake/embed_files.cmake):
// no front-end build step, nothing fetched at run time.
#include <string_view>

namespace bc {

struct WebAsset {
  std::string_view path;          // "/viewer.js"
  std::string_view content_type;  // "text/javascript; charset=utf-8"
  std::string_view body;
};

// The asset served at `path` ("/" is index.html); nullptr when there is none.
const WebAsset* find_web_asset(std::string_view path);

}  // namespace bc
