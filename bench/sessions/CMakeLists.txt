# fovea bench sessions: the recorder's cost per sample and write rate with every
# stream of a 2 kHz tracker, the flush (write + fdatasync) times, replay throughput.
add_executable(fovea-bench-sessions main.cpp)
target_link_libraries(fovea-bench-sessions PRIVATE fovea_bench_common fovea::recorder fovea_codec_xdf_replay
  fmt::fmt nlohmann_json::nlohmann_json)
