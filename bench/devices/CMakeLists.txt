add_executable(fovea-bench-devices main.cpp decode_cost.cpp pty_latency.cpp)
target_link_libraries(fovea-bench-devices PRIVATE fovea_bench_common fovea_sim_lib fovea::cpp fmt::fmt CLI11::CLI11)
add_dependencies(fovea-bench-devices fovead)
