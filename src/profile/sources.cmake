# profile: see include/pipescan/profile/.
list(APPEND PIPESCAN_CORE_SOURCES
)
