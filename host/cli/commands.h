#pragma once
// Each subcommand of the `brickcast` executable registers itself on the CLI11 app; its file
// holds its options and its run function.
#include <CLI/CLI.hpp>

namespace bc::cli {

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
