# pipescan-button: the push button's own small service (systemd/pipescan-button.service). It
# watches the button's GPIO line and starts/stops pipescand through systemd's D-Bus API.
add_executable(pipescan-button main.cpp)
target_link_libraries(pipescan-button PRIVATE pipescan::runtime)
pipescan_set_warnings(pipescan-button)
