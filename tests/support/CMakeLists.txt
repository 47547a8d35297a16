# Test support shared by the end-to-end tests (header-only).
add_library(fovea_test_support INTERFACE)
target_include_directories(fovea_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_test_support INTERFACE nlohmann_json::nlohmann_json)

# The per-thread allocation counter (alloc_count.h). An object library, so
# its malloc lands in the test executable itself and interposes libc's.
add_library(fovea_alloc_count OBJECT alloc_count.cpp)
target_include_directories(fovea_alloc_count PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
