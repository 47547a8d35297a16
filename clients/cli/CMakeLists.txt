# fovea: the user CLI. One file per subcommand; main.cpp holds the table.
add_executable(fovea_cli
  main.cpp cmd_bench.cpp cmd_calibrate.cpp cmd_decode.cpp cmd_doctor.cpp cmd_info.cpp cmd_plot.cpp cmd_seat.cpp cmd_streams.cpp cmd_tail.cpp
  cmd_record.cpp cmd_replay.cpp cmd_lsl.cpp
  record_format.cpp)
set_target_properties(fovea_cli PROPERTIES OUTPUT_NAME fovea)
target_link_libraries(fovea_cli PRIVATE fovea::cpp fovea::recorder fovea::replay_config fovea::lsl_outlets fmt::fmt nlohmann_json::nlohmann_json
  tomlplusplus::tomlplusplus)
install(TARGETS fovea_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT daemon)
