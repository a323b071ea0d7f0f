#pragma once
// Each subcommand of the `brickcast` executable registers itself on the CLI11 app; its file
// holds its options and its run function.
#include <string>

#include <CLI/CLI.hpp>

#include "host/scene/volume_file_scene.h"

namespace bc::cli {

// What a command takes where a scene goes: a scene JSON file or a volume (host/scene/volume_file_scene.h).
inline const char* const kSceneInputHelp =
    "Scene JSON file, or a volume with a default view: a file (NIfTI, NRRD, MetaImage), a Zarr/OME-Zarr or "
    "DICOM folder, FILE.h5 or FILE.h5:/dataset";
inline CLI::Validator scene_input_check() {
  return CLI::Validator([](std::string& s) { return scene_input_error(s); }, "SCENE|VOLUME");
}

void register_render_command(CLI::App& app);
void register_simulate_command(CLI::App& app);
void register_manager_command(CLI::App& app);
void register_agent_command(CLI::App& app);
void register_keygen_command(CLI::App& app);
void register_study_command(CLI::App& app);
void register_serve_command(CLI::App& app);
void register_info_command(CLI::App& app);
void register_tf_command(CLI::App& app);

}  // namespace bc::cli
