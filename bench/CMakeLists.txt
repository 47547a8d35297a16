# Measurement programs: each is fovea-bench-NAME, run by `fovea bench NAME`.
# They print JSON; none of them is a test.
add_subdirectory(common)
add_subdirectory(latency)
add_subdirectory(devices)
add_subdirectory(throughput)
add_subdirectory(command)
add_subdirectory(clock)
add_subdirectory(sessions)
add_subdirectory(seat)
# Science benches (filter, vergence, events, stability) live in science.cmake;
# any further bench family can add its own .cmake file here.
file(GLOB _fovea_bench_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_part ${_fovea_bench_parts})
  include(${_part})
endforeach()
