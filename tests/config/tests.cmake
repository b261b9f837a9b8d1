# Tests of the config module.
list(APPEND PIPESCAN_MODULE_TESTS
)
