set(_e2e_libs fovea::sim nlohmann_json::nlohmann_json)
fovea_gtest(iscan_e2e_test SOURCES iscan_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(fob_e2e_test SOURCES fob_e2e_test.cpp LIBS ${_e2e_libs})
fovea_gtest(smi_e2e_test SOURCES smi_e2e_test.cpp LIBS ${_e2e_libs})
