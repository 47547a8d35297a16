# Test support shared by the end-to-end tests (header-only).
add_library(fovea_test_support INTERFACE)
target_include_directories(fovea_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_test_support INTERFACE nlohmann_json::nlohmann_json)
