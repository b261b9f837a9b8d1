# Sources of the tether module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
)
