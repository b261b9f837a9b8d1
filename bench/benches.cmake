# One executable per bench, named after its .cpp file.
list(APPEND PIPESCAN_BENCHES
  scan_core_bench
  sim_bench
)
