# vision: see include/pipescan/vision/.
list(APPEND PIPESCAN_CORE_SOURCES
)
