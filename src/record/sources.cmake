# Sources of the record module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
)
