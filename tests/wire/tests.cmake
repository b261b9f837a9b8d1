# Tests of the wire module: codecs against docs/wire.md and src/wire/pipescan.proto.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/allocation_counter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_messages.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_ring_codec.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_schema.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_wire_limits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wire_test_data.cpp
)
