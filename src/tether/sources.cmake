# Sources of the tether module: the ZeroMQ ends of the tether (publisher, control, subscriber).
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/control_server.cpp
  ${CMAKE_CURRENT_LIST_DIR}/publisher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/subscriber.cpp
)
