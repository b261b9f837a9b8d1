# Benchmarks: speed lives here, not in tests. Each prints medians with ranges and the reference
# paper's figures beside ours. Each bench's sources are listed in bench/benches.cmake.
set(PIPESCAN_BENCHES)
include(${CMAKE_CURRENT_SOURCE_DIR}/benches.cmake)
foreach(bench IN LISTS PIPESCAN_BENCHES)
  add_executable(${bench} ${bench}.cpp bench_support.cpp allocation_counter.cpp paper_baseline.cpp)
  target_include_directories(${bench} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(${bench} PRIVATE pipescan::core Threads::Threads)
  pipescan_set_warnings(${bench})
endforeach()

# pipescan-bench: the whole daemon pipeline (threads, rings, tether to a live subscriber).
add_executable(pipescan-bench pipeline_bench.cpp bench_support.cpp background_load.cpp)
target_include_directories(pipescan-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(pipescan-bench PRIVATE pipescan::runtime)
pipescan_set_warnings(pipescan-bench)
