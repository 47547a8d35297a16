add_executable(fovea-make-vectors make_vectors.cpp dgram_vectors.cpp)
target_include_directories(fovea-make-vectors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea-make-vectors PRIVATE fovea::protocol nlohmann_json::nlohmann_json)

fovea_gtest(test_protocol_vectors SOURCES test_vectors.cpp
  LIBS fovea::client nlohmann_json::nlohmann_json)
target_include_directories(test_protocol_vectors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
add_dependencies(test_protocol_vectors fovea-make-vectors)

fovea_gtest(test_protocol_evolution SOURCES test_evolution.cpp LIBS fovea::client Threads::Threads rt)
target_include_directories(test_protocol_evolution PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})

# The "1.7" producer as a program, for the Python client's tests.
add_executable(fovea-test-future-producer future_producer_main.cpp)
target_include_directories(fovea-test-future-producer PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea-test-future-producer PRIVATE fovea::protocol rt)
set_target_properties(fovea-test-future-producer PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
