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

add_subdirectory(app)
