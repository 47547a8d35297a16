# Helpers shared by the bench programs: child processes, percentiles, keeping the CPUs awake.
add_library(fovea_bench_common STATIC subprocess.cpp keep_awake.cpp)
target_include_directories(fovea_bench_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_bench_common PUBLIC nlohmann_json::nlohmann_json PRIVATE fovea::foundation CLI11::CLI11 Threads::Threads)
