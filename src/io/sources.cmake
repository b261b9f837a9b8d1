# io: rig.yaml, and RUN directories (FORMAT.md) written and read one frame at a time.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/image_description.cpp
  ${CMAKE_CURRENT_LIST_DIR}/rig_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_writer.cpp
)
