# Tests of the tether module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/../wire/wire_test_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_backfill.cpp
)
