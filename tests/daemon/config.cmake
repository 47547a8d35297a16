# The configuration loader's refusals (daemon/config.*, adaptors/common/config_error.h).
fovea_gtest(fovea_config_test SOURCES ${CMAKE_CURRENT_SOURCE_DIR}/config_test.cpp LIBS fovead_core)
