# Tests of the sim module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_crawler_motion.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_effect_files.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_invert.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_pipe_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_ray_casting.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_real_scenarios.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_reflections.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_ring_light.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_scenario.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_simulator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_trajectory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_write_run.cpp
)
