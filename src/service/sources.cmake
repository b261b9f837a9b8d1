# Sources of the service module: systemd notifications, stage supervision for the watchdog,
# shutdown signals and stall fault injection.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/service_notifier.cpp
  ${CMAKE_CURRENT_LIST_DIR}/shutdown_signals.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_supervisor.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stall_injector.cpp
)
