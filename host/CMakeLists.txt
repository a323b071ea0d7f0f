# Files from and to outside: atomic writes, bounded JSON input, the data files shipped beside
# the binary. The base of every other library.
add_library(brickcast_io io/atomic_file.cpp io/json_input.cpp io/data_files.cpp io/loopback.cpp io/private_dir.cpp)
target_include_directories(brickcast_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_io PUBLIC nlohmann_json::nlohmann_json)

# Volumes: files and procedural sources, brick access, their caches.
add_library(brickcast_volume
  volume/volume_cache.cpp
  volume/decoded_copy.cpp
  volume/brick_grid.cpp
  volume/brick_data.cpp
  volume/brick_cache.cpp
  volume/brick_ranges.cpp
  volume/value_histogram.cpp
  volume/volume_checks.cpp
  volume/value_range.cpp
  volume/procedural_volume_source.cpp
  volume/raw_volume_source.cpp
  volume/memory_volume_source.cpp
  volume/compressed_size.cpp
  volume/itk_volume_source.cpp
  volume/hdf5_volume_source.cpp
  volume/zarr_volume_source.cpp
  volume/dicom_volume_source.cpp
  volume/reversed_axes.cpp
  volume/volume_pyramid.cpp
  volume/open_volume.cpp
)
target_include_directories(brickcast_volume PUBLIC ${PROJECT_SOURCE_DIR})
# ITK only privately: nothing outside itk_volume_source.cpp sees its headers.
target_link_libraries(brickcast_volume PUBLIC brickcast_io glm::glm Threads::Threads PRIVATE nlohmann_json::nlohmann_json spdlog::spdlog ${ITK_LIBRARIES} ZLIB::ZLIB)
# The chunked and sliced formats, each private to its own source file: libhdf5 (HDF5), zstd and
# blosc (Zarr chunks; zlib above), GDCM (DICOM series).
target_link_libraries(brickcast_volume PRIVATE PkgConfig::HDF5 PkgConfig::ZSTD PkgConfig::BLOSC gdcmMSFF)

# Scene, camera, sampling rule, tiles, images and the CPU compositor.
add_library(brickcast_render
  scene/camera.cpp
  scene/camera_framing.cpp
  scene/scene.cpp
  scene/scene_parser.cpp
  scene/transfer_function.cpp
  scene/tf_sources.cpp
  scene/histogram_tf.cpp
  scene/camera_path.cpp
  scene/volume_file_scene.cpp
)
target_include_directories(brickcast_render PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_render PUBLIC brickcast_volume brickcast_scheduler glm::glm nlohmann_json::nlohmann_json)
target_sources(brickcast_render PRIVATE
  render/frame_setup.cpp
  render/macrocells.cpp
  render/tile.cpp
  render/tile_footprint.cpp
  render/brick_lod.cpp
  render/brick_visibility.cpp
  render/image.cpp
  render/preintegration_table.cpp
  render/tf_segments.cpp
  render/domain_samples.cpp
  composite/cpu_compositor.cpp
)
add_subdirectory(vulkan)

# Image files.
find_package(tinyexr REQUIRED)
add_library(brickcast_image_io image_io/image_writers.cpp image_io/png_stream_writer.cpp)
target_include_directories(brickcast_image_io PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_image_io PUBLIC brickcast_render PRIVATE PkgConfig::SPNG tinyexr::tinyexr ZLIB::ZLIB)

# In-process frames: the DAG-ordered brick loop over any renderer and compositor.
add_library(brickcast_frame frame/local_frame.cpp frame/stripes.cpp frame/brick_runs.cpp)
target_include_directories(brickcast_frame PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_frame PUBLIC brickcast_render brickcast_scheduler brickcast_vulkan)

# The manager–agent protocol over ZeroMQ.
add_library(brickcast_protocol protocol/messages.cpp protocol/zmq_transport.cpp protocol/curve_keys.cpp protocol/scene_message.cpp protocol/survey_check.cpp)
target_include_directories(brickcast_protocol PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_protocol PUBLIC brickcast_render cppzmq)

# The manager: scheduler-driven ROUTER, agent launching, CURVE authentication.
add_library(brickcast_manager
  manager/manager.cpp
  manager/zap_authenticator.cpp
  manager/progress.cpp
  manager/trace_file.cpp
  manager/agent_launcher.cpp
)
target_include_directories(brickcast_manager PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_manager PUBLIC brickcast_protocol brickcast_frame brickcast_scheduler
  brickcast_vulkan spdlog::spdlog)

# The speed/accuracy study.
add_library(brickcast_study study/accuracy_study.cpp study/quality_choice.cpp)
target_include_directories(brickcast_study PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_study PUBLIC brickcast_frame brickcast_renderers)

# The viewer: a session over a warm pool, served over HTTP and WebSocket by Boost.Beast
# (header-only, in Debian's libboost-dev), with its page embedded in the binary.
set(web_dir ${CMAKE_CURRENT_SOURCE_DIR}/serve/web)
set(web_assets "${web_dir}/index.html|/index.html|text/html")
list(APPEND web_assets "${web_dir}/viewer.js|/viewer.js|text/javascript")
list(APPEND web_assets "${web_dir}/viewer.css|/viewer.css|text/css")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
  COMMAND ${CMAKE_COMMAND} -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp "-DINPUTS=${web_assets}"
          -P ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  DEPENDS ${web_dir}/index.html ${web_dir}/viewer.js ${web_dir}/viewer.css ${PROJECT_SOURCE_DIR}/cmake/embed_files.cmake
  COMMENT "Embedding the viewer page"
  VERBATIM)
add_library(brickcast_serve
  serve/page_messages.cpp
  serve/coarse_model.cpp
  serve/view_session.cpp
  serve/manager_frames.cpp
  serve/http_server.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/web_assets.cpp
)
target_include_directories(brickcast_serve PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(brickcast_serve PUBLIC brickcast_manager brickcast_study brickcast_image_io spdlog::spdlog
  PRIVATE Boost::headers Threads::Threads)

add_subdirectory(cli)
