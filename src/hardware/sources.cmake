# Sources of the hardware module: V4L2 cameras, GPIO encoder and button, device discovery.
list(APPEND PIPESCAN_RUNTIME_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/button_debouncer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/button_service.cpp
  ${CMAKE_CURRENT_LIST_DIR}/clock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/device_path.cpp
  ${CMAKE_CURRENT_LIST_DIR}/device_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/encoder_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/encoder_track.cpp
  ${CMAKE_CURRENT_LIST_DIR}/frame_converter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/frame_set_assembler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gpio_chip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/hardware_frame_source.cpp
  ${CMAKE_CURRENT_LIST_DIR}/libgpiod_chip.cpp
  ${CMAKE_CURRENT_LIST_DIR}/libv4l2_device.cpp
  ${CMAKE_CURRENT_LIST_DIR}/quadrature_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/retry_backoff.cpp
  ${CMAKE_CURRENT_LIST_DIR}/systemd_unit_control.cpp
  ${CMAKE_CURRENT_LIST_DIR}/v4l2_camera.cpp
  ${CMAKE_CURRENT_LIST_DIR}/v4l2_description.cpp
  ${CMAKE_CURRENT_LIST_DIR}/v4l2_frame_source.cpp
)
