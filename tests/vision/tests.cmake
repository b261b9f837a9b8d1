# Tests of the vision module.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_geometry_fits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_rectification_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stripe_acceptance.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stripe_ray_caster.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_wall_reasons.cpp
)
