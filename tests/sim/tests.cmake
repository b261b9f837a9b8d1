# Tests of the sim module.
list(APPEND PIPESCAN_MODULE_TESTS
)
