# vision: laser-stripe extraction, image-space ring tracking, per-point rectification, row
# stereo matching and the online laser-plane estimate.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/circle_fit.cpp
  ${CMAKE_CURRENT_LIST_DIR}/image_ring_tracker.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laser_plane_estimator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rectification_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/row_stereo_matcher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stripe_ray_caster.cpp
)
