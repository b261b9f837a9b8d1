%YAML:1.0
# Override file for the simulated demo (tools/demo, config/pipescand-sim.toml): the defects_300
# scenario driven at 90 mm/s, 3 mm per frame at 30 fps, so 1000 frames scan 3 m of pipe and pass
# the paper's defects at 380-560 mm.
motion:
  speed_mm_s: 90
