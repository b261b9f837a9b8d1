# Tests of the service module: sd_notify against a fake notification socket, stage
# supervision, stall injection and shutdown signals.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_service_notifier.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_shutdown_signals.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stage_supervisor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stall_injector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_watchdog_loop.cpp
  # Until the lead adds it to pipescan_test_support (tests/CMakeLists.txt):
)
