# Tests of the report module (json_reader.h, ply_reader.h: independent readers of the outputs;
# scan_run.h: a synthetic run, built on tests/map/synthetic_pipe.h).
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_number_formats.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_pictures.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_ply_mesh_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_scan_output.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_text_formats.cpp
)
