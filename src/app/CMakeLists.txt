# Thin executables over the core library. Each `pipescan` subcommand lives in its own file.
add_executable(pipescan
  main.cpp
  command_line.cpp
  sim_command.cpp
  process_command.cpp
  detect_command.cpp
  calibrate_command.cpp
  progress_line.cpp
)
target_include_directories(pipescan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan PRIVATE pipescan::core)
pipescan_set_warnings(pipescan)
