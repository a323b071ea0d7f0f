#pragma once
// Randomly generated pools (issue #17): scenarios nobody tuned the policies for. Grids from
// 2x2x2 to 8x8x6 and flat ones, 3-32 agents in 1-3 speed classes, owners' periodic
// interruptions of many periods and duty cycles (some agents never interrupted), blind and
// informed managers, held-tile budgets of 4-64 tiles. Each pool is a scenario document in
// the scenario file format, so it can be written out and read back by `brickcast simulate`.
#include <cstdint>

#include <nlohmann/json.hpp>

namespace bc::sched::sim {

// Pool `index` of the set drawn from `seed`: the same (seed, index) gives the same document
// on every platform (own generator, no standard distributions).
nlohmann::json random_pool(std::uint64_t seed, int index);

}  // namespace bc::sched::sim
