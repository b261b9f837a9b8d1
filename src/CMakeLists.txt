# The pure-algorithm library (STYLE.md "Layout"): common -> geometry -> vision -> profile -> map -> io -> report -> sim -> calibration.
# No threads, no I/O beyond files, no globals. Every executable, test and bench links it.
# Each module lists its sources explicitly in its own sources.cmake.
set(PIPESCAN_CORE_MODULES common geometry vision profile map io report sim calibration)
set(PIPESCAN_CORE_SOURCES)
foreach(module IN LISTS PIPESCAN_CORE_MODULES)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
endforeach()

add_library(pipescan_core STATIC ${PIPESCAN_CORE_SOURCES})
add_library(pipescan::core ALIAS pipescan_core)
target_include_directories(pipescan_core PUBLIC ${PROJECT_SOURCE_DIR}/include
                                         PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_include_directories(pipescan_core SYSTEM PUBLIC ${OpenCV_INCLUDE_DIRS})
target_link_libraries(pipescan_core PUBLIC ${OpenCV_LIBS} Eigen3::Eigen)
pipescan_set_warnings(pipescan_core)


# The daemon's runtime library: threads, tether, recorder, config, service and hardware, on top
# of the core. Modules: source (the FrameSource interface, simulated and recorded sources) ->
# hardware (V4L2, GPIO) -> wire (protobuf wire format) -> record (MCAP) -> config (TOML) -> service
# (systemd) -> tether (ZeroMQ) -> pipeline (threads, pools, queues) -> daemon (the edge: config
# into each module's options; pipescand's own main is in daemon/CMakeLists.txt).
# source, hardware and pipeline include neither config/ nor anything above them
# (tests/layering: the test "layering").
set(PIPESCAN_RUNTIME_MODULES source hardware wire record config service tether pipeline daemon)
set(PIPESCAN_RUNTIME_SOURCES)
set(PIPESCAN_RUNTIME_PROTOS)
foreach(module IN LISTS PIPESCAN_RUNTIME_MODULES)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/sources.cmake)
endforeach()

# Generated protobuf code, compiled without our warnings (it is not ours) and included as SYSTEM.
add_library(pipescan_wire_proto STATIC)
protobuf_generate(TARGET pipescan_wire_proto PROTOS ${PIPESCAN_RUNTIME_PROTOS}
                  IMPORT_DIRS ${CMAKE_CURRENT_SOURCE_DIR}
                  PROTOC_OUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_include_directories(pipescan_wire_proto SYSTEM PUBLIC ${CMAKE_CURRENT_BINARY_DIR}/generated)
target_link_libraries(pipescan_wire_proto PUBLIC protobuf::libprotobuf)

add_library(pipescan_runtime STATIC ${PIPESCAN_RUNTIME_SOURCES})
add_library(pipescan::runtime ALIAS pipescan_runtime)
target_include_directories(pipescan_runtime PUBLIC ${PROJECT_SOURCE_DIR}/include
                                            PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan_runtime PUBLIC pipescan::core pipescan_wire_proto cppzmq
                      PkgConfig::LIBZMQ tomlplusplus::tomlplusplus PkgConfig::LIBSYSTEMD
                      PkgConfig::LIBGPIOD PkgConfig::LIBV4L2 Threads::Threads)
pipescan_set_warnings(pipescan_runtime)

add_subdirectory(app)
add_subdirectory(daemon)
add_subdirectory(button)
