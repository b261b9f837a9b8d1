# Tests of the map module (synthetic_pipe.h: the synthetic wall used here and by the report tests).
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_cross_section_frame.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_defect_segmentation.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_map_memory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_ring_mesher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_run_metrics.cpp
)
