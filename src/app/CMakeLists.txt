# Thin executables over the core and runtime libraries. Each `pipescan` subcommand lives in its own file.
add_executable(pipescan
  main.cpp
  command_line.cpp
  sim_command.cpp
  process_command.cpp
  detect_command.cpp
  devices_command.cpp
  calibrate_command.cpp
  progress_line.cpp
  ring_stream.cpp
  station_command.cpp
)
target_include_directories(pipescan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan PRIVATE pipescan::runtime)
pipescan_set_warnings(pipescan)
