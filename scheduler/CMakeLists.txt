# The scheduling library: visibility DAG, obstacle flags, policies, and the discrete-event
# simulator that drives the scheduler as the real manager will. It depends on nothing of
# ZeroMQ, Vulkan or volumes (nlohmann_json only, for scenarios and traces). `brickcast`
# compiles host/cli/simulate_command.cpp against it.
add_library(brickcast_scheduler
  visibility_dag.cpp
  policy.cpp
  scheduler.cpp
  simulator/availability.cpp
  simulator/scenario.cpp
  simulator/simulator.cpp
  simulator/lower_bound.cpp
  simulator/clairvoyant.cpp
  simulator/trace_writer.cpp
  simulator/report.cpp
  simulator/random_pool.cpp
)
target_include_directories(brickcast_scheduler PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(brickcast_scheduler PUBLIC nlohmann_json::nlohmann_json)
set_source_files_properties(simulator/report.cpp PROPERTIES COMPILE_DEFINITIONS
  BRICKCAST_PLOT_SCRIPT="${CMAKE_CURRENT_SOURCE_DIR}/../tools/plot_simulation.py")

# Cost per scheduling decision at 32^3 bricks and hundreds of agents.
add_executable(brickcast_scheduler_bench bench/scheduler_bench.cpp)
target_link_libraries(brickcast_scheduler_bench PRIVATE brickcast_scheduler benchmark::benchmark)

# The random-pool benchmark and a scenario runner that needs no `brickcast` build:
# `brickcast_scheduler_pools --random 200 --seed 1` (the table of docs/scheduling.md).
add_executable(brickcast_scheduler_pools bench/pools.cpp)
target_link_libraries(brickcast_scheduler_pools PRIVATE brickcast_scheduler)

# Bricks stay where they are: reads per frame of a camera orbit with and without affinity
# (`brickcast_orbit_affinity --agents 8`, docs/scheduling.md).
add_executable(brickcast_orbit_affinity bench/orbit_affinity.cpp)
target_link_libraries(brickcast_orbit_affinity PRIVATE brickcast_scheduler)
