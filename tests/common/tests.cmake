# Tests of the common module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_log.cpp
)
