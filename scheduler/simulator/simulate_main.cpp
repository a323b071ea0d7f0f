// brickcast_simulate: the `simulate` subcommand alone, for the scheduler's own work before
// (and besides) the full `brickcast` executable. Same options, same exit codes.
#include <cstdio>

#include <CLI/CLI.hpp>

#include "host/cli/commands.h"
#include "host/error.h"

int main(int argc, char** argv) {
  CLI::App app{"brickcast_simulate: the scheduler simulator"};
  app.require_subcommand(1);
  bc::cli::register_simulate_command(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  } catch (const bc::Error& e) {
    std::fprintf(stderr, "brickcast: error: %s\n", e.what());
    return 1;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brickcast: internal error: %s\n", e.what());
    return 2;
  }
  return 0;
}
