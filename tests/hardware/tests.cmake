# Tests of the hardware module.
list(APPEND PIPESCAN_MODULE_TESTS
)
