# Tests of the profile module.
list(APPEND PIPESCAN_MODULE_TESTS
)
