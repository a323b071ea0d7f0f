// brickcast_scheduler_pools: the random-pool benchmark (issue #17) and `brickcast simulate`'s
// scenario runner, built from the scheduler library alone (no Vulkan, ZeroMQ or volumes).
//   brickcast_scheduler_pools --random N [--seed S] [--policy P ...] [--write DIR] [--json F] [--set KEY=JSON ...]
//   brickcast_scheduler_pools SCENARIO.json [--policy P ...] [--json F] [--trace T]
#include <cstdio>
#include <iostream>
#include <string>

#include "scheduler/error.h"
#include "scheduler/simulator/report.h"

int main(int argc, char** argv) {
  bc::sched::sim::SimulateOptions o;
  try {
    for (int i = 1; i < argc; ++i) {
      const std::string a = argv[i];
      auto value = [&]() -> std::string {
        if (i + 1 >= argc) throw bc::sched::Error(a + " wants a value");
        return argv[++i];
      };
      if (a == "--random")
        o.random_pools = std::stoi(value());
      else if (a == "--seed")
        o.seed = std::stoull(value());
      else if (a == "--policy")
        o.policies.push_back(value());
      else if (a == "--write")
        o.write_dir = value();
      else if (a == "--json")
        o.json_path = value();
      else if (a == "--set") {
        const std::string kv = value();
        const auto eq = kv.find('=');
        if (eq == std::string::npos || eq == 0) throw bc::sched::Error("--set wants KEY=JSON, got '" + kv + "'");
        o.set_keys.emplace_back(kv.substr(0, eq), kv.substr(eq + 1));
      } else if (a == "--trace")
        o.trace_path = value();
      else if (!a.empty() && a[0] == '-')
        throw bc::sched::Error("unknown option " + a);
      else
        o.scenario_path = a;
    }
    if (o.random_pools <= 0 && o.scenario_path.empty()) throw bc::sched::Error("give a scenario file or --random N");
    bc::sched::sim::run_simulate(o, std::cout);
  } catch (const bc::sched::Error& e) {
    std::fprintf(stderr, "brickcast_scheduler_pools: error: %s\n", e.what());
    return 1;
  } catch (const std::logic_error& e) {  // std::stoi and friends
    std::fprintf(stderr, "brickcast_scheduler_pools: error: bad number (%s)\n", e.what());
    return 1;
  }
  return 0;
}
