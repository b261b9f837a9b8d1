# Tests of the service module.
list(APPEND PIPESCAN_MODULE_TESTS
)
