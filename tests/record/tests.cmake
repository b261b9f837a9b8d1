# Tests of the record module.
list(APPEND PIPESCAN_MODULE_TESTS
)
