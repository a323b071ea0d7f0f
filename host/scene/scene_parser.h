#pragma once
// Scene files: JSON (nlohmann-json) with the keys of README "Scene files". Every unknown key,
// wrong type and out-of-range value is an error naming the file and the key path.
#include <filesystem>
#include <span>
#include <string>

#include <nlohmann/json_fwd.hpp>

#include "host/scene/scene.h"

namespace bc {

// Reads `file`, applies `overrides` ("path.to.key=JSON", as --set on the command line) and
// parses the result. Relative volume paths are taken from the scene file's folder.
Scene load_scene(const std::filesystem::path& file, std::span<const std::string> overrides = {});

// Parses a scene document; `source` names it in errors, `base_dir` anchors relative paths.
Scene parse_scene(const nlohmann::json& doc, const std::string& source, const std::filesystem::path& base_dir);

// Sets doc[path] = value for "a.b.c=JSON" (intermediate objects are created). A value that is
// not valid JSON is taken as a string, so --set volume.file=x.nii works unquoted.
void apply_override(nlohmann::json& doc, const std::string& assignment);

}  // namespace bc
