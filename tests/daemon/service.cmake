# The service manager's side channels (daemon/systemd_notify.*), over real sockets.
fovea_gtest(fovea_systemd_notify_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/systemd_notify_test.cpp
            LIBS fovead_core)
