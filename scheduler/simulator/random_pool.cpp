#include "scheduler/simulator/random_pool.h"

#include <algorithm>
#include <cmath>
#include <string>

#include "scheduler/simulator/random.h"

namespace bc::sched::sim {

namespace {

using nlohmann::json;

int pick(Random& r, int lo, int hi) {
  return lo + static_cast<int>(r.next() % static_cast<std::uint64_t>(hi - lo + 1));
}
// Rounded so that the documents stay readable and exact when written out.
double round3(double x) { return std::round(x * 1000) / 1000; }

}  // namespace

json random_pool(std::uint64_t seed, int index) {
  // Each pool draws from its own stream: pool i does not depend on how pool i-1 came out.
  Random r(seed * 0x9e3779b97f4a7c15ull + static_cast<std::uint64_t>(index) * 0xd1b54a32d192ed03ull + 1);
  json s;
  s["name"] = "pool-" + std::to_string(seed) + "-" + std::to_string(index);
  int g[3];
  if (pick(r, 0, 3) == 0) {  // flat: one layer (or one row of layers)
    g[0] = pick(r, 2, 12);
    g[1] = pick(r, 2, 12);
    g[2] = 1;
  } else {
    g[0] = pick(r, 2, 8);
    g[1] = pick(r, 2, 8);
    g[2] = pick(r, 2, 6);
  }
  s["grid"] = {g[0], g[1], g[2]};
  const int n = g[0] * g[1] * g[2];
  const int view = pick(r, 0, 5);
  if (view == 0) {
    s["direction"] = {pick(r, -1, 1), pick(r, -1, 1), pick(r, 0, 1) ? 1 : -1};
  } else {
    // Outside at a corner or a side (mostly), or inside the volume.
    const bool inside = view == 1;
    json eye = json::array();
    for (int a = 0; a < 3; ++a)
      eye.push_back(round3(inside ? r.uniform(0, g[a]) : r.uniform(-0.5 * g[a] - 1, 1.5 * g[a] + 1)));
    s["eye"] = eye;
  }
  if (pick(r, 0, 1))
    s["brick_cost"] = {{"random", {{"min", 0.5}, {"max", 2.0}}}};
  else
    s["brick_cost"] = 1;

  // Agents: 1-3 speed classes, 3-32 agents in all, class speeds up to 8x apart.
  const int classes = pick(r, 1, 3);
  const int total = pick(r, 3, 32);
  std::vector<int> counts(classes, 1);
  for (int i = classes; i < total; ++i) ++counts[pick(r, 0, classes - 1)];
  const double base = round3(r.uniform(10, 100));  // seconds per unit cost of the fastest class
  const bool knows = pick(r, 0, 1) == 1;
  json agents = json::array();
  for (int c = 0; c < classes; ++c) {
    const double spc = c == 0 ? base : round3(base * r.uniform(1.2, 8.0));
    json a{{"name", "class" + std::to_string(c)}, {"count", counts[c]}, {"seconds_per_cost", spc}};
    // Owners: periodic interruptions with periods from a fraction of a brick to many bricks
    // and duty cycles up to 80 %, or none for the class.
    if (pick(r, 0, 3) != 0) {
      const double period = round3(spc * std::exp(r.uniform(std::log(0.3), std::log(30.0))));
      const double duty = r.uniform(0.05, 0.8);
      a["availability"] = {{"periodic",
                            {{"period", period},
                             {"unavailable", round3(period * duty)},
                             {"offset", round3(r.uniform(0, period))},
                             {"offset_step", round3(r.uniform(0, period))}}}};
    }
    agents.push_back(a);
  }
  s["agents"] = agents;
  const double tile = 1 << 20;
  json transfer{{"tile_bytes", tile}};
  if (pick(r, 0, 2) == 0) {
    transfer["latency_s"] = round3(base * r.uniform(0, 0.05));
  }
  s["transfer"] = transfer;
  if (pick(r, 0, 3) == 0) s["composite_s"] = round3(base * r.uniform(0, 0.02));
  const int budget_tiles = std::clamp(static_cast<int>(std::lround(std::exp2(r.uniform(2, 6)))), 4, 64);
  s["held_tile_budget_bytes"] = budget_tiles * tile;
  s["manager_knows_owner"] = knows;
  s["seed"] = pick(r, 1, 1 << 20);
  s["description"] = std::to_string(n) + " bricks, " + std::to_string(total) + " agents in " + std::to_string(classes) +
                     " speed classes, budget " + std::to_string(budget_tiles) + " tiles, " +
                     (knows ? "informed" : "blind") + " manager";
  return s;
}

}  // namespace bc::sched::sim
