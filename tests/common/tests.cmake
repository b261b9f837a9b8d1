# Tests of the common module.
list(APPEND PIPESCAN_MODULE_TESTS
)
