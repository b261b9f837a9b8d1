# Tests of the map module.
list(APPEND PIPESCAN_MODULE_TESTS
)
