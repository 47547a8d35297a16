add_executable(fovea-make-vectors make_vectors.cpp)
target_include_directories(fovea-make-vectors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea-make-vectors PRIVATE fovea::protocol nlohmann_json::nlohmann_json)

fovea_gtest(test_protocol_vectors SOURCES test_vectors.cpp
  LIBS fovea::client nlohmann_json::nlohmann_json)
target_include_directories(test_protocol_vectors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(test_protocol_vectors fovea-make-vectors)
