// Bricks stay where they are, in the simulator: a camera orbit of F frames on N equal agents,
// each frame a fresh scheduler (as the manager starts one per frame), with and without the
// affinity rule (docs/scheduling.md). An agent keeps every brick it rendered; one that renders a
// brick it does not hold pays `read` seconds more (the measured ratio on this machine: reading
// or generating a 64-cell brick takes about twice as long as rendering it on one thread).
//   brickcast_orbit_affinity [--agents N] [--grid G] [--frames F] [--read S] [--policy P]
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <string>
#include <vector>

#include "scheduler/policy.h"
#include "scheduler/scheduler.h"
#include "scheduler/simulator/scenario.h"
#include "scheduler/simulator/simulator.h"

namespace {

using namespace bc::sched;

struct Totals {
  std::vector<int> reads;
  std::vector<double> makespan;
};

Totals orbit(int agents, int grid, int frames, double read_s, const std::string& policy, bool affinity) {
  const auto n = static_cast<std::size_t>(grid) * grid * grid;
  std::vector<std::vector<bool>> holds(agents, std::vector<bool>(n, false));
  std::vector<std::int32_t> home;
  Totals t;
  const PolicyConfig p = parse_policy(policy);
  for (int f = 0; f < frames; ++f) {
    sim::Scenario s;
    s.name = "orbit";
    s.grid.counts = {grid, grid, grid};
    // One turn about z in `frames` steps, 30 degrees above the equator (orthographic).
    const double a = 2 * M_PI * f / frames + 0.3;
    s.view.orthographic = true;
    s.view.direction = {-std::cos(a) * std::cos(0.52), -std::sin(a) * std::cos(0.52), -std::sin(0.52)};
    for (int i = 0; i < agents; ++i) s.agents.push_back({"agent-" + std::to_string(i), 1.0, 0, sim::kNever, {}});
    s.brick_cost.assign(n, 1.0);
    s.tile_bytes.assign(n, 0);
    s.read_s = read_s;
    s.holds = holds;
    s.home = home;
    s.affinity = affinity;
    const sim::PolicyResult r = sim::simulate(s, p);
    t.reads.push_back(r.reads);
    t.makespan.push_back(r.makespan);
    home.assign(n, kNoGroup);
    for (std::size_t b = 0; b < n; ++b) {
      if (r.rendered_by[b] == kNoAgent) continue;
      home[b] = r.rendered_by[b];
      holds[r.rendered_by[b]][b] = true;
    }
  }
  return t;
}

}  // namespace

int main(int argc, char** argv) {
  int agents = 8, grid = 8, frames = 10;
  double read_s = 2.0;
  std::string policy = "combined";
  for (int i = 1; i + 1 < argc; i += 2) {
    const std::string k = argv[i];
    if (k == "--agents")
      agents = std::atoi(argv[i + 1]);
    else if (k == "--grid")
      grid = std::atoi(argv[i + 1]);
    else if (k == "--frames")
      frames = std::atoi(argv[i + 1]);
    else if (k == "--read")
      read_s = std::atof(argv[i + 1]);
    else if (k == "--policy")
      policy = argv[i + 1];
    else {
      std::fprintf(stderr, "unknown option %s\n", argv[i]);
      return 2;
    }
  }
  if (agents < 1 || grid < 1 || frames < 1 || !(read_s >= 0)) {
    std::fprintf(stderr, "--agents, --grid and --frames must be >= 1, --read >= 0\n");
    return 2;
  }
  try {
    const Totals off = orbit(agents, grid, frames, read_s, policy, false);
    const Totals on = orbit(agents, grid, frames, read_s, policy, true);
    std::printf("%d agents, %d^3 bricks of cost 1 s, reading a brick %.2f s, %s, %d-frame orbit\n", agents, grid,
                read_s, policy.c_str(), frames);
    std::printf("%5s %14s %14s %12s %12s\n", "frame", "reads (off)", "reads (on)", "time (off)", "time (on)");
    int sum_off = 0, sum_on = 0;
    double t_off = 0, t_on = 0;
    for (int f = 0; f < frames; ++f) {
      std::printf("%5d %14d %14d %10.2f s %10.2f s\n", f + 1, off.reads[f], on.reads[f], off.makespan[f],
                  on.makespan[f]);
      if (f > 0) {
        sum_off += off.reads[f];
        sum_on += on.reads[f];
        t_off += off.makespan[f];
        t_on += on.makespan[f];
      }
    }
    std::printf("frames 2-%d: %d reads without affinity, %d with; %.2f s against %.2f s\n", frames, sum_off, sum_on,
                t_off, t_on);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "brickcast_orbit_affinity: %s\n", e.what());
    return 1;
  }
  return 0;
}
