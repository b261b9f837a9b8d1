# pipescand: the robot's measuring daemon (the systemd service).
add_executable(pipescand main.cpp daemon.cpp)
target_link_libraries(pipescand PRIVATE pipescan::runtime)
pipescan_set_warnings(pipescand)
