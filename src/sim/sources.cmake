# sim: the simulated robot (pipe, motion, cameras, encoder) and its ground truth.
list(APPEND PIPESCAN_CORE_SOURCES
  # Scenarios: built-in ones, override files, the checks before rendering.
  ${CMAKE_CURRENT_LIST_DIR}/scenario.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scenario_file.cpp
  ${CMAKE_CURRENT_LIST_DIR}/scenario_validation.cpp
  # The world: the pipe with its defects and generated pits, the robot's motion.
  ${CMAKE_CURRENT_LIST_DIR}/corrosion_pits.cpp
  ${CMAKE_CURRENT_LIST_DIR}/pipe_model.cpp
  ${CMAKE_CURRENT_LIST_DIR}/robot_trajectory.cpp
  ${CMAKE_CURRENT_LIST_DIR}/motion_timeline.cpp
  ${CMAKE_CURRENT_LIST_DIR}/vibration.cpp
  ${CMAKE_CURRENT_LIST_DIR}/crawler_clock.cpp
  ${CMAKE_CURRENT_LIST_DIR}/counter_rng.cpp
  # Ray casting against the wall: whole rows in float, exact hits near defects in double.
  ${CMAKE_CURRENT_LIST_DIR}/bulk_wall_caster.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wall_ray_caster.cpp
  # Sensor models: rays, textures, laser sheet, the IR and colour cameras, blur, noise.
  ${CMAKE_CURRENT_LIST_DIR}/camera_rays.cpp
  ${CMAKE_CURRENT_LIST_DIR}/colour_camera_renderer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/gaussian_blur.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ir_camera_renderer.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laser_sheet.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laser_speckle.cpp
  ${CMAKE_CURRENT_LIST_DIR}/debris.cpp
  ${CMAKE_CURRENT_LIST_DIR}/glare_patches.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mirror_sheet.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_sectors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sensor_bloom.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sensor_noise.cpp
  ${CMAKE_CURRENT_LIST_DIR}/wall_texture.cpp
  # The composition, and RUN directories with their ground truth.
  ${CMAKE_CURRENT_LIST_DIR}/simulator.cpp
  ${CMAKE_CURRENT_LIST_DIR}/run_truth.cpp
  ${CMAKE_CURRENT_LIST_DIR}/write_run.cpp
)
# The renderer's per-pixel loops are written to vectorise; -O3 lets GCC do so (the default
# RelWithDebInfo -O2 uses only its very-cheap vectoriser cost model), and -fno-math-errno lets
# sqrt stay an instruction instead of a branch to libm, -fno-trapping-math lets selects between
# arithmetic results be branch-free (nothing here uses floating-point exceptions). None of these
# changes a result (no -ffast-math): the images are the same bit for bit as at -O2.
set_source_files_properties(${CMAKE_CURRENT_LIST_DIR}/bulk_wall_caster.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/camera_rays.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/colour_camera_renderer.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/gaussian_blur.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/ir_camera_renderer.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/laser_sheet.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/laser_speckle.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/debris.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/glare_patches.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/mirror_sheet.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/sensor_bloom.cpp
  ${CMAKE_CURRENT_LIST_DIR}/laser_speckle.cpp
  ${CMAKE_CURRENT_LIST_DIR}/debris.cpp
  ${CMAKE_CURRENT_LIST_DIR}/glare_patches.cpp
  ${CMAKE_CURRENT_LIST_DIR}/mirror_sheet.cpp
  ${CMAKE_CURRENT_LIST_DIR}/ring_sectors.cpp
  ${CMAKE_CURRENT_LIST_DIR}/sensor_bloom.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/sensor_noise.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/simulator.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/wall_ray_caster.cpp
                            ${CMAKE_CURRENT_LIST_DIR}/wall_texture.cpp
                            PROPERTIES COMPILE_OPTIONS "-O3;-fno-math-errno;-fno-trapping-math")
