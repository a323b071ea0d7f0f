add_executable(brickcast
  main.cpp
  render_command.cpp
  simulate_command.cpp
  manager_command.cpp
  agent_command.cpp
  keygen_command.cpp
  study_command.cpp
  serve_command.cpp
  info_command.cpp
  tf_command.cpp
  frame_report.cpp
  distributed_options.cpp
  frame_sequence.cpp
)
target_link_libraries(brickcast PRIVATE
  brickcast_serve brickcast_study brickcast_manager brickcast_agent brickcast_frame brickcast_renderers brickcast_vulkan brickcast_image_io
  brickcast_volume brickcast_scheduler CLI11::CLI11 spdlog::spdlog nlohmann_json::nlohmann_json)
# build/brickcast, as the README's commands say.
set_target_properties(brickcast PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR})

# The files the binary runs (host/io/data_files.h): copied beside build/brickcast as
# build/share/brickcast, and installed as PREFIX/share/brickcast beside PREFIX/bin/brickcast.
set(brickcast_data
  ${PROJECT_SOURCE_DIR}/tools/slurm/brickcast-agent.sbatch:slurm
  ${PROJECT_SOURCE_DIR}/tools/plot_study.py:.
  ${PROJECT_SOURCE_DIR}/tools/plot_simulation.py:.
)
foreach(entry ${brickcast_data})
  string(REPLACE ":" ";" parts ${entry})
  list(GET parts 0 file)
  list(GET parts 1 folder)
  get_filename_component(name ${file} NAME)
  configure_file(${file} ${CMAKE_BINARY_DIR}/share/brickcast/${folder}/${name} COPYONLY)
  install(FILES ${file} DESTINATION share/brickcast/${folder}
          PERMISSIONS OWNER_READ OWNER_WRITE OWNER_EXECUTE GROUP_READ GROUP_EXECUTE WORLD_READ WORLD_EXECUTE)
endforeach()
install(TARGETS brickcast RUNTIME DESTINATION bin)
