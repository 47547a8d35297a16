# End-to-end tests: a real fovead process, real shm, UDP and Unix sockets.
fovea_gtest(test_e2e SOURCES test_access.cpp test_calibration.cpp test_commands.cpp test_cpu_latency.cpp test_data_path.cpp
  test_demand.cpp test_clock_sync.cpp test_derived_streams.cpp test_predicted_stream.cpp test_robustness.cpp test_stream_table.cpp
  test_udp_reload.cpp test_udp_streams.cpp
  LIBS fovea::cpp fovea::foundation fovea_test_support fmt::fmt tomlplusplus::tomlplusplus)
add_dependencies(test_e2e fovead fovea-test-c-reader fovea_cli)

# UDP from off the host: return-routability (issue 11) and no reply longer
# than its request.
fovea_gtest(test_e2e_udp_cookie SOURCES test_udp_cookie.cpp test_udp_reply_size.cpp LIBS fovea::cpp fovea_test_support
  fmt::fmt tomlplusplus::tomlplusplus)
add_dependencies(test_e2e_udp_cookie fovead)

# The motion seat's envelope, lease and watchdog through a real fovead.
fovea_gtest(test_seat_e2e SOURCES test_seat.cpp LIBS fovea::cpp fovea_test_support fmt::fmt)
add_dependencies(test_seat_e2e fovead fovea-sim)

# libfovea's hot path: empty reads, waits and receives allocate nothing (a
# per-thread allocation counter), and a queued datagram costs no poll.
fovea_gtest(test_e2e_client_hot_path SOURCES test_client_hot_path.cpp LIBS fovea::client fovea::foundation fovea_test_support fovea_alloc_count)
add_dependencies(test_e2e_client_hot_path fovead)
