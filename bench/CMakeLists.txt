# Benchmark programs: one executable per bench, fovea-bench-NAME, printing JSON.
# `fovea bench NAME ...` runs bin/fovea-bench-NAME. Each bench family lives in
# its own .cmake file (science.cmake: filter, vergence, events, stability;
# the latency bench adds latency.cmake), so they do not collide.
file(GLOB _fovea_bench_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_part ${_fovea_bench_parts})
  include(${_part})
endforeach()
