# Thin executables over the core and runtime libraries. Each `pipescan` subcommand lives in its own file.

# The surface station's parts (receiver, journal, backfill bookkeeping, the OUT writer fed by a
# message stream), a library of their own so that tests/station can test them one by one.
add_library(pipescan_station STATIC
  missing_rings.cpp
  ring_stream.cpp
  station_journal.cpp
  station_receiver.cpp
  progress_line.cpp
)
target_include_directories(pipescan_station PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan_station PUBLIC pipescan::runtime)
pipescan_set_warnings(pipescan_station)

add_executable(pipescan
  main.cpp
  command_line.cpp
  sim_command.cpp
  process_command.cpp
  detect_command.cpp
  devices_command.cpp
  calibrate_command.cpp
  station_command.cpp
)
target_include_directories(pipescan PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan PRIVATE pipescan_station pipescan::runtime)
pipescan_set_warnings(pipescan)
