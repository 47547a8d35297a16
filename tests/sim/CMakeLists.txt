set(_e2e_libs fovea::sim nlohmann_json::nlohmann_json)
fovea_gtest(iscan_e2e_test SOURCES iscan_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(fob_e2e_test SOURCES fob_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(smi_e2e_test SOURCES smi_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(serial_pacing_test SOURCES serial_pacing_test.cpp LIBS ${_e2e_libs})
fovea_gtest(skeleton_e2e_test SOURCES skeleton_e2e_test.cpp LIBS ${_e2e_libs} fovea::cpp fovea_test_support)
add_dependencies(skeleton_e2e_test fovead)

# Regression suite (gpsd's .log/.chk design): every device log replays
# through a pty or UDP into its adaptor; the output must match the .chk.
file(GLOB _device_logs ${CMAKE_CURRENT_SOURCE_DIR}/../data/devices/*.log)
foreach(_log ${_device_logs})
  get_filename_component(_name ${_log} NAME_WE)
  string(REGEX REPLACE "\\.log$" ".chk" _chk ${_log})
  add_test(NAME regress.${_name} COMMAND fovea-sim regress ${_log} --chk ${_chk})
  set_tests_properties(regress.${_name} PROPERTIES TIMEOUT 60)
endforeach()
# The harness must notice a wrong expectation.
add_test(NAME regress.detects-mismatch COMMAND fovea-sim regress
  ${CMAKE_CURRENT_SOURCE_DIR}/../data/devices/iscan-clean.log
  --chk ${CMAKE_CURRENT_SOURCE_DIR}/../data/devices/iscan-disconnect.chk)
set_tests_properties(regress.detects-mismatch PROPERTIES WILL_FAIL TRUE TIMEOUT 60)
fovea_gtest(hid_e2e_test SOURCES hid_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(mouse_e2e_test SOURCES mouse_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(probe_test SOURCES probe_test.cpp LIBS ${_e2e_libs})
fovea_gtest(probe_rate_test SOURCES probe_rate_test.cpp LIBS fovea_sim_lib)
fovea_gtest(daemon_devices_test SOURCES daemon_devices_test.cpp LIBS ${_e2e_libs} fovea::cpp fovea_test_support)
add_dependencies(daemon_devices_test fovead fovea-sim)
fovea_gtest(daemon_many_devices_test SOURCES daemon_many_devices_test.cpp LIBS ${_e2e_libs} fovea_test_support)
add_dependencies(daemon_many_devices_test fovead)

# The `fovea decode` command line on real captures: a Flock log and the HID
# emulator's report stream.
add_test(NAME decode.cli-fob-log COMMAND sh -c
  "$<TARGET_FILE:fovea_cli> decode fob --group < ${CMAKE_CURRENT_SOURCE_DIR}/../data/devices/fob-clean.log | head -1 | grep -q '\"addr\":1,\"x_in\"'")
add_test(NAME decode.cli-hid-emulator COMMAND sh -c
  "$<TARGET_FILE:fovea-sim> hid --seconds 0.3 | $<TARGET_FILE:fovea_cli> decode hid | grep -c gaze_x_um | awk '{exit !($1 >= 15)}'")
fovea_gtest(seat_e2e_test SOURCES seat_e2e_test.cpp LIBS ${_e2e_libs} PkgConfig::MODBUS)
fovea_gtest(seat_canopen_e2e_test SOURCES seat_canopen_e2e_test.cpp LIBS ${_e2e_libs} fovea::seat_can_bus)
fovea_gtest(seat_model_test SOURCES seat_model_test.cpp LIBS ${_e2e_libs})
fovea_gtest(seat_head_world_e2e_test SOURCES seat_head_world_e2e_test.cpp LIBS ${_e2e_libs} fovea::cpp fovea_test_support PkgConfig::MODBUS)
add_dependencies(seat_head_world_e2e_test fovead)
# "No allocation per sample": drivers under the device loop, with a per-thread allocation counter.
fovea_gtest(hot_path_alloc_test SOURCES hot_path_alloc_test.cpp LIBS ${_e2e_libs} fovea::device_loop fovea_alloc_count fovea_test_support)
