# Tests of the pipeline module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_pipeline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_sequence_gaps.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_sim_source_time.cpp
)
