# Install.AMovedInstallRunsItsPlotScript: `cmake --install` into a prefix, move the prefix, and
# the moved binary still runs its shipped plot script (share/brickcast, found from the binary's
# own place, not from the source tree). Needs /usr/bin/python3 with matplotlib, as --plot does.
set(root ${BUILD_DIR}/install-test)
file(REMOVE_RECURSE ${root})
execute_process(COMMAND ${CMAKE_COMMAND} --install ${BUILD_DIR} --prefix ${root}/first
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "cmake --install failed: ${rc}")
endif()
foreach(f bin/brickcast share/brickcast/slurm/brickcast-agent.sbatch share/brickcast/plot_study.py
          share/brickcast/plot_simulation.py)
  if(NOT EXISTS ${root}/first/${f})
    message(FATAL_ERROR "cmake --install did not install ${f}")
  endif()
endforeach()
file(RENAME ${root}/first ${root}/moved)
execute_process(COMMAND ${CMAKE_COMMAND} -E env --unset=BRICKCAST_PLOT_SCRIPT --unset=BRICKCAST_DATA_DIR
                        ${root}/moved/bin/brickcast simulate ${SOURCE_DIR}/tools/scenarios/section5.4-pause0.json
                        --policy combined --plot ${root}/plot
                WORKING_DIRECTORY ${root} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc EQUAL 0)
  message(FATAL_ERROR "the moved binary failed (${rc}):\n${out}\n${err}")
endif()
foreach(png plot-progress.png plot-timeline.png)
  if(NOT EXISTS ${root}/${png})
    message(FATAL_ERROR "the moved binary's plot script wrote no ${png}:\n${out}\n${err}")
  endif()
endforeach()
file(REMOVE_RECURSE ${root})
