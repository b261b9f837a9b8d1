# Tests of the app module.
list(APPEND PIPESCAN_MODULE_TESTS
)
