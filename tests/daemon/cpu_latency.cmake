# The PM QoS CPU wake-latency request (daemon/cpu_latency.*): its bytes on a
# plain file, its failures, and the kernel's own device when root can read it.
fovea_gtest(fovea_cpu_latency_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/cpu_latency_test.cpp LIBS fovead_core)
