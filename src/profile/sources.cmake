# profile: the cross-section, the pipe axis, odometry, the ring's colour and the scan core that
# runs them per frame.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/axis_estimator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/cross_section_fitter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/distance_fusion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fusion_stage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_colourizer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scan_core.cpp
  ${CMAKE_CURRENT_LIST_DIR}/slip_detector.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_agreement.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_stage.cpp
  ${CMAKE_CURRENT_LIST_DIR}/visual_odometry.cpp
)
