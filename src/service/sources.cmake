# Sources of the service module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
)
