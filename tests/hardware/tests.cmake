# Tests of the hardware module: the production camera, GPIO and button code against emulated
# drivers (emulated_v4l2, emulated_gpio), the pure parts directly.
list(APPEND PIPESCAN_MODULE_TESTS
  ${CMAKE_CURRENT_LIST_DIR}/emulated_gpio.cpp
  ${CMAKE_CURRENT_LIST_DIR}/emulated_v4l2.cpp
  ${CMAKE_CURRENT_LIST_DIR}/frame_encoding.cpp
  ${CMAKE_CURRENT_LIST_DIR}/private_dbus.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_button_debouncer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_button_service.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_device_report.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_encoder_reader.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_encoder_track.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_frame_converter.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_frame_set_assembler.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_layering.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_production_seams.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_quadrature_decoder.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_retry_backoff.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_v4l2_camera.cpp
  ${CMAKE_CURRENT_LIST_DIR}/test_v4l2_frame_source.cpp
)
