# Sources of the hardware module.
list(APPEND PIPESCAN_RUNTIME_SOURCES
)
