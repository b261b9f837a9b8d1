# Sources of the pipeline module: threads, pools and queues.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/capture_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/fusion_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/invariant.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pipeline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/publish_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sequence_gaps.cpp
  ${CMAKE_CURRENT_LIST_DIR}/slot_pool.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_snapshot.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stage_table.cpp
  ${CMAKE_CURRENT_LIST_DIR}/stereo_loop.cpp
  ${CMAKE_CURRENT_LIST_DIR}/tether_sink.cpp
  ${CMAKE_CURRENT_LIST_DIR}/thread_placement.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wake_event.cpp
)
