# libFuzzer targets, one file per parser of untrusted bytes (docs/fuzzing.md).
# Only with FOVEA_FUZZ=ON (clang; cmake/FoveaFuzz.cmake instruments every
# library). `make fuzz SECONDS=N` builds `fovea_fuzzers` in build-fuzz/,
# writes the seed corpora and runs each target N seconds.
set(_render ${PROJECT_SOURCE_DIR}/clients/render/src)
add_custom_target(fovea_fuzzers)

# fovea_fuzzer(NAME SOURCES src... LIBS lib...): binary fuzz/bin/fuzz_NAME.
function(fovea_fuzzer name)
  cmake_parse_arguments(F "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(fuzz_${name} ${F_SOURCES})
  target_include_directories(fuzz_${name} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  target_link_libraries(fuzz_${name} PRIVATE ${F_LIBS})
  target_link_options(fuzz_${name} PRIVATE -fsanitize=fuzzer)
  set_target_properties(fuzz_${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz/bin)
  add_dependencies(fovea_fuzzers fuzz_${name})
endfunction()

# Device codecs, as the adaptors feed them.
fovea_fuzzer(iscan SOURCES fuzz_iscan.cpp LIBS fovea::codec_iscan)
fovea_fuzzer(smi SOURCES fuzz_smi.cpp LIBS fovea::codec_smi)
fovea_fuzzer(fob SOURCES fuzz_fob.cpp LIBS fovea::codec_fob)
fovea_fuzzer(hid_descriptor SOURCES fuzz_hid_descriptor.cpp LIBS fovea::codec_hid)
fovea_fuzzer(hid_report SOURCES fuzz_hid_report.cpp LIBS fovea::codec_hid)
fovea_fuzzer(mouse SOURCES fuzz_mouse.cpp LIBS fovea::codec_mouse)
# The motion seat's codecs: CANopen frames from the drives, Modbus feedback registers, serial feedback strings.
fovea_fuzzer(seat_canopen SOURCES fuzz_seat_canopen.cpp LIBS fovea::codec_seat_canopen)
fovea_fuzzer(seat_serial SOURCES fuzz_seat_serial.cpp LIBS fovea::codec_seat_serial)
fovea_fuzzer(seat_modbus SOURCES fuzz_seat_modbus.cpp LIBS fovea::codec_seat_modbus)
fovea_fuzzer(skeleton SOURCES fuzz_skeleton.cpp LIBS fovea::codec_skeleton)
# Files: device logs, CAN logs (candump), the daemon's configuration.
fovea_fuzzer(device_log SOURCES fuzz_device_log.cpp LIBS fovea::transport)
fovea_fuzzer(candump SOURCES fuzz_candump.cpp LIBS fovea::seat_can_bus)
fovea_fuzzer(config SOURCES fuzz_config.cpp LIBS fovead_core)
# A running daemon's sockets: control lines, command packets, datagrams.
fovea_fuzzer(control SOURCES fuzz_control.cpp LIBS fovead_core)
fovea_fuzzer(command SOURCES fuzz_command.cpp LIBS fovead_core)
fovea_fuzzer(daemon_datagram SOURCES fuzz_daemon_datagram.cpp LIBS fovead_core)
# Recordings given to fovea replay / fovea plot.
fovea_fuzzer(xdf SOURCES fuzz_xdf.cpp LIBS fovea::xdf fovea::codec_xdf_replay)
# The client library: datagrams reaching a UDP subscriber.
fovea_fuzzer(client_datagram SOURCES fuzz_client_datagram.cpp LIBS fovea::client)
# The renderer's inputs (its parsers only, not the GL library).
find_package(glm REQUIRED)
fovea_fuzzer(gaze_script SOURCES fuzz_gaze_script.cpp ${_render}/gaze_source.cpp ${_render}/gaze_daemon.cpp
             ${_render}/display_gaze.cpp
             LIBS fovea::client glm::glm)
target_include_directories(fuzz_gaze_script PRIVATE ${_render})
target_compile_definitions(fuzz_gaze_script PRIVATE FOVEA_VIEW_HAVE_LIBFOVEA=1 GLM_FORCE_CTOR_INIT)
fovea_fuzzer(dem SOURCES fuzz_dem.cpp ${_render}/dem.cpp)
target_include_directories(fuzz_dem PRIVATE ${_render})

# The seed corpora (a plain program; the flags above instrument it harmlessly).
add_executable(fuzz_make_seeds make_seeds.cpp ${_render}/dem.cpp)
target_include_directories(fuzz_make_seeds PRIVATE ${_render})
target_link_libraries(fuzz_make_seeds PRIVATE fovea::transport fovea::codec_hid fovea::codec_mouse fovea::xdf
                      fovea::session_channels fovea::seat_can_bus fovea::codec_skeleton)
set_target_properties(fuzz_make_seeds PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz/bin)
add_dependencies(fovea_fuzzers fuzz_make_seeds)

# A segment with a hostile layout, read through libfovea; its seed is laid
# out by the daemon's own Segment.
fovea_fuzzer(segment SOURCES fuzz_segment.cpp LIBS fovea::client)
add_executable(fuzz_make_segment_seed make_segment_seed.cpp)
target_link_libraries(fuzz_make_segment_seed PRIVATE fovead_core)
set_target_properties(fuzz_make_segment_seed PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/fuzz/bin)
add_dependencies(fuzz_segment fuzz_make_segment_seed)
