# calibration: chessboard detection, camera/stereo calibration, the rig check, and a board-view
# renderer for testing against known truth. See include/pipescan/calibration/.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/board_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/board_pose_generator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/board_view_renderer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/calibration_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/camera_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/capture_detections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/chessboard.cpp
  ${CMAKE_CURRENT_LIST_DIR}/corner_coverage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/image_set.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laser_pairing.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rig_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rig_check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_check.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_calibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/text_format.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/view_selection.cpp
)
