cmake_minimum_required(VERSION 3.25)
project(pipescan VERSION 0.1.0 DESCRIPTION "Pipe inspection crawler: stereo IR laser-ring profiling"
        LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  # The measuring code is only meaningful optimised; debug builds are asked for explicitly.
  set(CMAKE_BUILD_TYPE RelWithDebInfo CACHE STRING "Build type" FORCE)
endif()

option(PIPESCAN_WERROR "Treat compiler warnings as errors (CI sets this)" OFF)
option(PIPESCAN_BUILD_TESTS "Build the Catch2 test suite" ON)
option(PIPESCAN_BUILD_BENCH "Build the benchmarks in bench/" ON)
option(PIPESCAN_NATIVE "Tune for the build machine's CPU (-march=native); off for portable packages" OFF)

list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
include(PipescanWarnings)
include(PipescanDependencies)

add_subdirectory(src)
if(PIPESCAN_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PIPESCAN_BUILD_BENCH)
  add_subdirectory(bench)
endif()
