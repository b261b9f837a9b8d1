# Sources of the pipeline module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
)
