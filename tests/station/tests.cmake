# Tests of the surface station's parts (src/app, library pipescan_station).
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/../wire/wire_test_data.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_missing_rings.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_station_journal.cpp
)
