# End-to-end tests of pipescand and the station, run as separate processes.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/child_process.cpp
  ${CMAKE_CURRENT_LIST_DIR}/daemon_test_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/../wire/wire_test_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_daemon.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_daemon_inputs.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_daemon_log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_station.cpp
)
