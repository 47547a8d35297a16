add_executable(fovea-bench-clock main.cpp)
target_link_libraries(fovea-bench-clock PRIVATE fovea_bench_common fovea::client fovea::foundation fmt::fmt
  CLI11::CLI11 nlohmann_json::nlohmann_json)
add_dependencies(fovea-bench-clock fovead)
