# sim: see include/pipescan/sim/.
list(APPEND PIPESCAN_CORE_SOURCES
)
