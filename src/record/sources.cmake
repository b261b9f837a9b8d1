# record: MCAP log files (https://mcap.dev/spec) - writer, crash-tolerant reader, rotating recorder.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/crc32.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mcap_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mcap_writer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/recorder.cpp
)
