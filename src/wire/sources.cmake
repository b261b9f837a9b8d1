# wire: the tether's protobuf wire format (docs/wire.md), codecs between the core's value types
# and the messages of pipescan.proto, and the schema that MCAP recordings embed.
list(APPEND PIPESCAN_RUNTIME_PROTOS ${CMAKE_CURRENT_LIST_DIR}/pipescan.proto)
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/backfill.cpp
  ${CMAKE_CURRENT_LIST_DIR}/control.cpp
  ${CMAKE_CURRENT_LIST_DIR}/daemon_status.cpp
  ${CMAKE_CURRENT_LIST_DIR}/envelope.cpp
  ${CMAKE_CURRENT_LIST_DIR}/position_mark.cpp
  ${CMAKE_CURRENT_LIST_DIR}/raw_frame_set.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/schema.cpp
)
