# [events] configuration keys reach the event detector (daemon/graph/stage_params.h).
fovea_gtest(test_events_config SOURCES ${CMAKE_CURRENT_LIST_DIR}/events_config_test.cpp LIBS fovead_core)
