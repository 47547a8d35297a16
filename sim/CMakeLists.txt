# Device emulators, replay and the regression harness; binary fovea-sim.
add_library(fovea_sim_lib STATIC
  common/pty.cpp common/tcp_link.cpp
  emulators/serial_emulator.cpp emulators/iscan_emulator.cpp emulators/fob_emulator.cpp
  emulators/smi_emulator.cpp emulators/hid_emulator.cpp
  emulators/seat_model.cpp emulators/seat_emulator.cpp emulators/seat_serial_emulator.cpp
  emulators/seat_modbus_emulator.cpp emulators/seat_canopen_emulator.cpp seat_cli.cpp
  replay.cpp replay_clock.cpp can_replay.cpp traffic_tee.cpp harness.cpp probe.cpp probe_rate.cpp)
add_library(fovea::sim ALIAS fovea_sim_lib)
target_include_directories(fovea_sim_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}
  ${CMAKE_CURRENT_SOURCE_DIR}/common ${CMAKE_CURRENT_SOURCE_DIR}/emulators)
target_link_libraries(fovea_sim_lib PUBLIC fovea::observer fovea::transport fovea::adaptors fovea::device_loop
  fovea::codec_iscan fovea::codec_fob fovea::codec_smi fovea::codec_hid fovea::codec_mouse
  fovea::codec_seat_serial fovea::codec_seat_modbus fovea::seat_can_bus PkgConfig::MODBUS
  Threads::Threads)

add_executable(fovea-sim main.cpp)
target_link_libraries(fovea-sim PRIVATE fovea_sim_lib fovea::decode CLI11::CLI11)
install(TARGETS fovea-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT daemon)

# `fovea decode` and `fovea probe` run these (the CLI itself links only the
# client library; like `fovea bench NAME` -> fovea-bench-NAME).
add_executable(fovea-decode decode_main.cpp)
target_link_libraries(fovea-decode PRIVATE fovea::decode)
add_executable(fovea-probe probe_main.cpp)
target_link_libraries(fovea-probe PRIVATE fovea_sim_lib)
install(TARGETS fovea-decode fovea-probe RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT daemon)
