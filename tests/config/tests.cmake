# Tests of the config module: pipescand's TOML file, its errors, overrides and the shipped files.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/config_test_text.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_config_errors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_config_overrides.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_daemon_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_shipped_config.cpp
)
# The shipped config/ files and README are read from the source tree.
set_property(SOURCE ${CMAKE_CURRENT_LIST_DIR}/test_shipped_config.cpp APPEND PROPERTY
             COMPILE_DEFINITIONS PIPESCAN_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
