# map: the cross-section frame, mesh building, the deviation field, defect segmentation and the
# run's figures (pure code on plain data; files are written in report).
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/cross_section_frame.cpp
  ${CMAKE_CURRENT_LIST_DIR}/defect_segmenter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/deviation_map.cpp
  ${CMAKE_CURRENT_LIST_DIR}/map_overview.cpp
  ${CMAKE_CURRENT_LIST_DIR}/profile_series.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_deviation_filter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_mesher.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_metrics.cpp
)
