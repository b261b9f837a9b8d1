# The daemon's edge: the one place that turns the validated config into each module's options
# (daemon/options_from_config.h), for pipescand, pipescan-button, the CLI and the tests.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/options_from_config.cpp
)
