# io: see include/pipescan/io/.
list(APPEND PIPESCAN_CORE_SOURCES
)
