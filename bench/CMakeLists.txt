# Measurement programs: each is fovea-bench-NAME, run by `fovea bench NAME`.
# They print JSON; none of them is a test.
add_subdirectory(common)
add_subdirectory(latency)
