# The scheduling library: visibility DAG, obstacle flags, policies and the simulator.
# It depends on nothing of ZeroMQ, Vulkan or volumes.
add_library(brickcast_scheduler
  visibility_dag.cpp
)
target_include_directories(brickcast_scheduler PUBLIC ${PROJECT_SOURCE_DIR})
