# Tests of the io module: rig.yaml and RUN directories against FORMAT.md.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/io_test_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_colour_timestamps.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_rig_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_run_files.cpp
)
