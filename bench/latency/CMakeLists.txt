add_executable(fovea-bench-latency main.cpp orchestrate.cpp reader.cpp floor.cpp)
target_compile_definitions(fovea-bench-latency PRIVATE
  FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}" FOVEA_VENV_PYTHON="${FOVEA_VENV_PYTHON}")
target_link_libraries(fovea-bench-latency PRIVATE fovea_bench_common fovea::cpp fmt::fmt CLI11::CLI11)
add_dependencies(fovea-bench-latency fovead)
