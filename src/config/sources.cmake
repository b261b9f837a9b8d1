# config: pipescand's TOML file (toml++), validated at start-up into DaemonConfig.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/config_overrides.cpp
  ${CMAKE_CURRENT_LIST_DIR}/daemon_config.cpp
  ${CMAKE_CURRENT_LIST_DIR}/toml_reader.cpp
)
