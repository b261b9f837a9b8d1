# Tests of the record module: MCAP writer and reader, crash safety, recovery from damage, seek and
# follow, the recorder, `pipescan process` on damaged recordings (a child process, with the
# daemon tests' helper), and our files read by Foxglove's reference reader (tools/mcap-check,
# needs Node.js and tools/setup's npm ci).
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/record_test_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_crash_safety.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_mcap_check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_mcap_files.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_mcap_recovery.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_mcap_seek.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_process_damaged.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_recorder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../daemon/child_process.cpp
)
# tests/CMakeLists.txt passes only PIPESCAN_BINARY_DIR; check.js lives in the source tree.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/test_mcap_check.cpp PROPERTIES
  COMPILE_DEFINITIONS "PIPESCAN_SOURCE_DIR=\"${PROJECT_SOURCE_DIR}\"")
