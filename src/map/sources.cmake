# map: see include/pipescan/map/.
list(APPEND PIPESCAN_CORE_SOURCES
)
