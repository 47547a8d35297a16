# fovea bench throughput: samples/s through the whole stage graph in-process,
# writer cost against 1..64 waiting readers, instructions per sample (callgrind).
add_executable(fovea-bench-throughput main.cpp graph_rate.cpp writer_cost.cpp callgrind.cpp)
target_link_libraries(fovea-bench-throughput PRIVATE fovea_bench_common fovead_core fovea::observer fovea::client
  fmt::fmt CLI11::CLI11 Threads::Threads)
