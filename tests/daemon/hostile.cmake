# The daemon's boundaries against hostile local clients (issue 11).
fovea_gtest(fovea_control_server_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/control_server_test.cpp
            LIBS fovead_core)
fovea_gtest(fovea_command_server_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/command_server_test.cpp
            LIBS fovead_core)
fovea_gtest(fovea_access_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/access_test.cpp LIBS fovead_core)
