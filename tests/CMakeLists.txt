# Catch2 (Debian's 2.13) test executables, one per module; ctest runs each test case on its own.
include(Catch)

add_library(pipescan_catch_main OBJECT catch_main.cpp)
target_link_libraries(pipescan_catch_main PUBLIC Catch2::Catch2)

# Test-only helpers (ground-truth scoring, temporary directories) shared by the modules' tests.
add_library(pipescan_test_support STATIC support/temp_dir.cpp support/notify_socket.cpp
                                         support/scenario_score.cpp)
target_include_directories(pipescan_test_support PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan_test_support PUBLIC pipescan::core Catch2::Catch2)
pipescan_set_warnings(pipescan_test_support)

# The accuracy figures of simulated runs (the tests assert the bars; this prints them).
add_executable(pipescan-score support/score_report.cpp)
target_link_libraries(pipescan-score PRIVATE pipescan_test_support pipescan::core)
pipescan_set_warnings(pipescan-score)

set(PIPESCAN_CORE_TEST_MODULES common geometry vision profile map io report sim calibration app)
set(PIPESCAN_RUNTIME_TEST_MODULES wire record config service tether pipeline hardware station daemon)
foreach(module IN LISTS PIPESCAN_CORE_TEST_MODULES PIPESCAN_RUNTIME_TEST_MODULES)
  set(PIPESCAN_MODULE_TESTS)
  include(${CMAKE_CURRENT_SOURCE_DIR}/${module}/tests.cmake)
  # ctest splits a discovered test name at ';', and the halves then match no Catch test and
  # pass without running: refuse such names (e.g. "a; b") at configure time.
  foreach(source IN LISTS PIPESCAN_MODULE_TESTS)
    file(STRINGS ${source} badNames REGEX "TEST_CASE\\(\"[^\"]*;")
    if(badNames)
      message(FATAL_ERROR "${source}: a TEST_CASE name holds ';', which ctest cannot run: ${badNames}")
    endif()
  endforeach()
  if(PIPESCAN_MODULE_TESTS)
    add_executable(pipescan_tests_${module} ${PIPESCAN_MODULE_TESTS})
    target_link_libraries(pipescan_tests_${module} PRIVATE pipescan_catch_main
                          pipescan_test_support pipescan::core)
    if(module IN_LIST PIPESCAN_RUNTIME_TEST_MODULES)
      target_link_libraries(pipescan_tests_${module} PRIVATE pipescan::runtime)
    endif()
    if(module STREQUAL "station")
      target_link_libraries(pipescan_tests_station PRIVATE pipescan_station)
    endif()
    pipescan_set_warnings(pipescan_tests_${module})
    catch_discover_tests(pipescan_tests_${module} TEST_PREFIX "${module}:"
                         PROPERTIES ENVIRONMENT "PIPESCAN_BINARY_DIR=${PROJECT_BINARY_DIR}")
  endif()
endforeach()
