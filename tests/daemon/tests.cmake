# Tests of the daemon module.
list(APPEND PIPESCAN_MODULE_TESTS
)
