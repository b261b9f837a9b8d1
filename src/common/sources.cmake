# common: vocabulary types shared by every module (header-only for now).
list(APPEND PIPESCAN_CORE_SOURCES)
