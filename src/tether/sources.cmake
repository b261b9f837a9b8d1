# Sources of the tether module: the ZeroMQ ends of the tether (publisher, control, subscriber,
# backfill).
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/backfill_client.cpp
  ${CMAKE_CURRENT_LIST_DIR}/backfill_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/control_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/publisher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/recording_index.cpp
  ${CMAKE_CURRENT_LIST_DIR}/subscriber.cpp
)
