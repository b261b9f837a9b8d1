# Tests of the geometry module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_camera_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stereo_rectification.cpp
)
