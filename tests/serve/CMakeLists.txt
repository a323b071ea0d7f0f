add_executable(brickcast_serve_tests
  page_messages_test.cpp
  coarse_model_test.cpp
  view_session_test.cpp
  http_server_test.cpp
  serve_command_test.cpp
)
target_include_directories(brickcast_serve_tests PRIVATE ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_serve_tests PRIVATE brickcast_serve brickcast_agent_cpu Boost::headers GTest::gtest_main)
target_compile_definitions(brickcast_serve_tests PRIVATE BRICKCAST_EXE="$<TARGET_FILE:brickcast>"
  BRICKCAST_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
add_dependencies(brickcast_serve_tests brickcast)
# The session tests start agent processes and bind ports: one at a time.
gtest_discover_tests(brickcast_serve_tests PROPERTIES RUN_SERIAL TRUE TIMEOUT 120)

# The page in a real browser (Debian's chromium, playwright-core from tests/browser, installed by
# tools/setup.sh): orbit, transfer function, saved scene == render, a refused value.
add_test(NAME Browser.ViewerPageOrbitsEditsSavesAndShowsErrors
         COMMAND node ${CMAKE_CURRENT_SOURCE_DIR}/../browser/viewer_test.mjs --brickcast $<TARGET_FILE:brickcast>
                 --scene ${PROJECT_SOURCE_DIR}/scenes/ml256.json
                 --screenshot ${CMAKE_BINARY_DIR}/viewer-screenshot.png)
set_tests_properties(Browser.ViewerPageOrbitsEditsSavesAndShowsErrors PROPERTIES RUN_SERIAL TRUE TIMEOUT 180)
