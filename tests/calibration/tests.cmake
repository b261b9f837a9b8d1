# Tests of the calibration module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/simulated_session.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_board_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_board_view_renderer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_chessboard.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_corner_coverage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_image_set.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_rig_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_recovered_rig_scan.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_rig_check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_run_check.cpp
)
