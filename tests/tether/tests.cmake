# Tests of the tether module.
list(APPEND PIPESCAN_MODULE_TESTS
)
