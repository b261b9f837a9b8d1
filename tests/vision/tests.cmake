# Tests of the vision module.
list(APPEND PIPESCAN_MODULE_TESTS
)
