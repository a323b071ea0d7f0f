// brickcast: one executable, one subcommand per job (render, simulate, ...).
#include <cstdio>
#include <exception>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "host/cli/commands.h"
#include "host/error.h"
#include "scheduler/error.h"

int main(int argc, char** argv) {
  CLI::App app{"brickcast: distributed bricked direct volume rendering"};
  app.require_subcommand(1);
  bc::cli::register_render_command(app);
  bc::cli::register_simulate_command(app);
  bc::cli::register_manager_command(app);
  bc::cli::register_agent_command(app);
  bc::cli::register_keygen_command(app);
  bc::cli::register_study_command(app);
  bc::cli::register_serve_command(app);
  bc::cli::register_info_command(app);
  bc::cli::register_tf_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const bc::Error& e) {
    std::fprintf(stderr, "brickcast: error: %s\n", e.what());
    return 1;
  } catch (const bc::sched::Error& e) {  // the scheduler's own (a bad --trace path, a scenario)
    std::fprintf(stderr, "brickcast: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brickcast: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
