# Tests of the pipeline module: the queues, pools and events between the threads, the stage
# table, and the whole pipeline against the sequential scan core.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/test_background_load.cpp
  # The bench's background load, under which the latency figures are measured (issue 12).
  ${PROJECT_SOURCE_DIR}/bench/background_load.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_fork_join.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_index_queue.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_pipeline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_sequence_gaps.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_sim_source_time.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_slot_pool.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_stage_table.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_tether_sink.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_thread_placement.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_wake_event.cpp
)
