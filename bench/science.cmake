# ---- Science benches (filter, vergence, events, stability) ----------------
# Each prints JSON on stdout; docs/accuracy.md records their numbers.
foreach(_b filter events vergence stability)
  add_executable(fovea-bench-${_b} ${CMAKE_CURRENT_LIST_DIR}/bench_${_b}.cpp)
  target_include_directories(fovea-bench-${_b} PRIVATE ${CMAKE_CURRENT_LIST_DIR} ${PROJECT_SOURCE_DIR}/daemon/stages)
  target_link_libraries(fovea-bench-${_b} PRIVATE fovea_stages fovea_observer nlohmann_json::nlohmann_json)
endforeach()
# The events bench runs bench/remodnav_labels.py (REMoDNaV baseline row).
target_link_libraries(fovea-bench-events PRIVATE fovea_bench_common)
target_compile_definitions(fovea-bench-events PRIVATE FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# Gaze at display time: the predictor stage, evaluated through libfovea's
# fovea_predict_gaze (what a client calls).
add_executable(fovea-bench-predict ${CMAKE_CURRENT_LIST_DIR}/bench_predict.cpp)
target_include_directories(fovea-bench-predict PRIVATE ${CMAKE_CURRENT_LIST_DIR} ${PROJECT_SOURCE_DIR}/daemon/stages)
target_link_libraries(fovea-bench-predict PRIVATE fovea_stages fovea_observer fovea_client nlohmann_json::nlohmann_json)
