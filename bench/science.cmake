# ---- Science benches (filter, vergence, events, stability) ----------------
# Each prints JSON on stdout; docs/accuracy.md records their numbers.
foreach(_b filter events vergence stability)
  add_executable(fovea-bench-${_b} ${CMAKE_CURRENT_LIST_DIR}/bench_${_b}.cpp)
  target_include_directories(fovea-bench-${_b} PRIVATE ${CMAKE_CURRENT_LIST_DIR} ${PROJECT_SOURCE_DIR}/daemon/stages)
  target_link_libraries(fovea-bench-${_b} PRIVATE fovea_stages fovea_observer nlohmann_json::nlohmann_json)
endforeach()
