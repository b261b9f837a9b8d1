# Sources of the config module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
)
