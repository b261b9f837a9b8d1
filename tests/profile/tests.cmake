# Tests of the profile module (and the scan core end to end on the simulator).
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_cross_section.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_distance_fusion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_real_pipe_accuracy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_ring_colourizer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_scan_accuracy.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_slip_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stereo_agreement.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_visual_odometry.cpp
)
