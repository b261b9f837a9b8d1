# common: vocabulary types shared by every module, the text helpers every writer and decoder
# uses (finite_number: the one number formatter of our text files; utf8_text: UTF-8 checks),
# and log: the daemon modules' logger (levels, categories; the core's one global, see log.h).
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/finite_number.cpp
  ${CMAKE_CURRENT_LIST_DIR}/log.cpp
  ${CMAKE_CURRENT_LIST_DIR}/utf8_text.cpp
)
