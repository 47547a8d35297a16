# Helpers shared by the bench programs: child processes, percentiles.
add_library(fovea_bench_common STATIC subprocess.cpp)
target_include_directories(fovea_bench_common PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_bench_common PUBLIC nlohmann_json::nlohmann_json)
