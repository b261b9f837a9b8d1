# Every dependency comes from a Debian 12 package (tools/setup installs them) and is found with
# CMake's own mechanisms. Third-party headers are included as SYSTEM so our warnings stay ours.
find_package(OpenCV 4.6 REQUIRED COMPONENTS core imgproc imgcodecs calib3d video)
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(Boost 1.74 REQUIRED)
find_package(Threads REQUIRED)
find_package(PkgConfig REQUIRED)
if(PIPESCAN_BUILD_TESTS)
  find_package(Catch2 2.13 REQUIRED)
endif()

# The daemon's runtime (src/ runtime modules): tether, wire format, config, service, hardware.
find_package(Protobuf 3.21 REQUIRED)
find_package(cppzmq REQUIRED)
find_package(tomlplusplus 3 REQUIRED)
pkg_check_modules(LIBZMQ REQUIRED IMPORTED_TARGET libzmq>=4.3)
pkg_check_modules(LIBSYSTEMD REQUIRED IMPORTED_TARGET libsystemd>=252)
pkg_check_modules(LIBGPIOD REQUIRED IMPORTED_TARGET libgpiod>=1.6)
pkg_check_modules(LIBV4L2 REQUIRED IMPORTED_TARGET libv4l2)
