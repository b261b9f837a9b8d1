# One executable per bench, named after its .cpp file.
list(APPEND PIPESCAN_BENCHES
)
