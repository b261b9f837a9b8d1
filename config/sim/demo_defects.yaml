%YAML:1.0
# Override file for `pipescan sim` used by tools/demo: the defects_300 scenario driven at
# 60 mm/s (2 mm per frame at 30 fps), so a short demo reaches the defects at 380-560 mm.
motion:
  speed_mm_s: 60
