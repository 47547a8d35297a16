fovea_gtest(test_stage_graph SOURCES test_stage_graph.cpp LIBS fovead_core)
fovea_gtest(test_seat_gaze SOURCES test_seat_gaze.cpp LIBS fovead_core)
fovea_gtest(test_head_world SOURCES test_head_world.cpp LIBS fovead_core)
