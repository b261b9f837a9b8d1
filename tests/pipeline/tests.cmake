# Tests of the pipeline module.
list(APPEND PIPESCAN_MODULE_TESTS
)
