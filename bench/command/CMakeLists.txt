add_executable(fovea-bench-command main.cpp)
target_link_libraries(fovea-bench-command PRIVATE fovea_bench_common fovea::protocol fovea::foundation fmt::fmt CLI11::CLI11)
add_dependencies(fovea-bench-command fovead)
