# sim: the simulated robot (pipe, motion, cameras, encoder) and its ground truth.
list(APPEND PIPESCAN_CORE_SOURCES
  ${CMAKE_CURRENT_LIST_DIR}/counter_rng.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pipe_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robot_trajectory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_truth.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scenario.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scenario_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/simulator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wall_texture.cpp
  ${CMAKE_CURRENT_LIST_DIR}/write_run.cpp
)
# The renderer's per-pixel loops are written to vectorise; -O3 lets GCC do so (the default
# RelWithDebInfo -O2 uses only its very-cheap vectoriser cost model), and -fno-math-errno lets
# sqrt stay an instruction instead of a branch to libm, -fno-trapping-math lets selects between
# arithmetic results be branch-free (nothing here uses floating-point exceptions).
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/simulator.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/wall_texture.cpp
                            PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
