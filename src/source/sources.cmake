# Sources of the source module: where frame sets come from (the FrameSource interface), and the
# simulated and recorded sources. The cameras' source is in hardware/, on top of this module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/replay_source.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sim_source.cpp
)
