# Tests of the io module.
list(APPEND PIPESCAN_MODULE_TESTS
)
