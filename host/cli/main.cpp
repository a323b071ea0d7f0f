// brickcast: one executable, one subcommand per job (render, simulate, ...).
#include <csignal>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <optional>

#include <spdlog/spdlog.h>
#include <CLI/CLI.hpp>

#include "host/cli/commands.h"
#include "host/error.h"
#include "host/volume/volume_cache.h"
#include "scheduler/error.h"

int main(int argc, char** argv) {
  // Past a file-size limit, a write fails with EFBIG and AtomicFile reports the file, instead of
  // SIGXFSZ killing the process with a temporary left behind.
  std::signal(SIGXFSZ, SIG_IGN);
  CLI::App app{"brickcast: distributed bricked direct volume rendering"};
  app.require_subcommand(1);
  app.fallthrough();  // --cache-max may follow the subcommand; set before they are made, they inherit it
  std::optional<double> cache_max_gib;
  app.add_option("--cache-max", cache_max_gib,
                 "GiB the cache folder (~/.cache/brickcast) may hold; the least recently used go first (default 16)")
      ->check(CLI::NonNegativeNumber);
  app.parse_complete_callback([&] {
    // Through the environment, so the agents a command starts keep the same limit.
    if (cache_max_gib) ::setenv("BRICKCAST_CACHE_MAX", std::to_string(*cache_max_gib).c_str(), 1);
    (void)bc::cache_limit_bytes();  // a bad BRICKCAST_CACHE_MAX is refused before any work
  });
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
