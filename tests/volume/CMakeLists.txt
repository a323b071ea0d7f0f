add_executable(brickcast_volume_tests
  procedural_test.cpp
  raw_test.cpp
  file_formats_test.cpp
  bad_files_test.cpp
  value_range_test.cpp
  colin27_file_test.cpp
  ghost_layers_test.cpp
  fuzz_regressions_test.cpp
  range_cache_test.cpp
  value_histogram_test.cpp
  cache_limit_test.cpp
  hdf5_test.cpp
  zarr_test.cpp
  dicom_test.cpp
  dicom_writer.cpp
  hdf5_writer.cpp
  pyramid_test.cpp
  chunked_render_test.cpp
  test_files.cpp
)
target_link_libraries(brickcast_volume_tests PRIVATE brickcast_volume GTest::gtest_main nlohmann_json::nlohmann_json ZLIB::ZLIB
  # The tests write HDF5, Zarr chunks and DICOM slices with the libraries themselves; the
  # chunked formats' render check renders in process.
  PkgConfig::HDF5 PkgConfig::ZSTD PkgConfig::BLOSC gdcmMSFF brickcast_frame brickcast_agent_cpu)
gtest_discover_tests(brickcast_volume_tests)
