# Pure signal-processing stages (no I/O): every .cpp in stages/.
file(GLOB FOVEA_STAGE_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/stages/*.cpp)
add_library(fovea_stages STATIC ${FOVEA_STAGE_SOURCES})
add_library(fovea::stages ALIAS fovea_stages)
target_include_directories(fovea_stages PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_stages PUBLIC fovea::protocol fovea::foundation)

# The seat's envelope, trajectory shaper and washout filter: pure, no I/O
# (seat/seat_service.cpp, the lease and watchdog, is part of the daemon).
add_library(fovea_seat STATIC
  seat/burst_profile.cpp
  seat/envelope.cpp
  seat/seat_config.cpp
  seat/seat_shaper.cpp
  seat/seat_ticker.cpp
  seat/washout.cpp)
add_library(fovea::seat ALIAS fovea_seat)
target_include_directories(fovea_seat PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_seat PUBLIC fovea::protocol fovea::foundation fovea::adaptor_api)

# The daemon as a library (tests drive it in-process too) plus its main.
add_library(fovead_core STATIC
  access.cpp
  calibration_service.cpp
  command_router.cpp
  command_server.cpp
  config.cpp
  config_check.cpp
  connection_limits.cpp
  control_server.cpp
  cpu_latency.cpp
  daemon.cpp
  device_runner.cpp
  device_set.cpp
  event_loop.cpp
  graph/events_node.cpp
  graph/filter_node.cpp
  graph/gaze3d_node.cpp
  graph/head_world_node.cpp
  graph/predict_node.cpp
  graph/seat_attitude.cpp
  graph/stage_graph.cpp
  request_fields.cpp
  runtime_dir.cpp
  seat/seat_service.cpp
  segment.cpp
  segment_name.cpp
  wait_file.cpp
  systemd_notify.cpp
  udp_cookie.cpp
  udp_publisher.cpp
  udp_streams.cpp
  udp_time.cpp
  unix_listener.cpp)
target_include_directories(fovead_core PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_compile_definitions(fovead_core PRIVATE FOVEA_VERSION="${PROJECT_VERSION}")
# libcrypto: the HMAC of the UDP return-routability cookies (udp_cookie.cpp).
find_package(OpenSSL REQUIRED COMPONENTS Crypto)
target_link_libraries(fovead_core PUBLIC fovea::stages fovea::seat fovea::adaptors fovea::adaptor_api fovea::device_loop
  Threads::Threads rt PRIVATE OpenSSL::Crypto)

add_executable(fovead main.cpp)
target_link_libraries(fovead PRIVATE fovead_core CLI11::CLI11)
install(TARGETS fovead RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT daemon)
