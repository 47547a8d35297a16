fovea_gtest(test_stage_graph SOURCES test_stage_graph.cpp LIBS fovead_core)
