# A C11 client process used by the end-to-end tests (built as C on purpose).
add_executable(fovea-test-c-reader c_reader.c)
set_target_properties(fovea-test-c-reader PROPERTIES C_STANDARD 11 C_EXTENSIONS OFF)
target_link_libraries(fovea-test-c-reader PRIVATE fovea::client)

# libfovea as a game links it: installed, found with find_package(Fovea) and with pkg-config.
add_test(NAME clients.install_and_consume
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(clients.install_and_consume PROPERTIES TIMEOUT 120 RESOURCE_LOCK fovea_build_install) # cmake --install, as tests/service does

# The C++ wrapper as C++17 (game engines) and as C++20: one test file, two builds.
foreach(_std 17 20)
  fovea_gtest(test_cpp_wrapper_cxx${_std} SOURCES test_cpp_wrapper.cpp LIBS fovea::cpp rt)
  set_target_properties(test_cpp_wrapper_cxx${_std} PROPERTIES
    CXX_STANDARD ${_std} CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
  target_include_directories(test_cpp_wrapper_cxx${_std} PRIVATE ${PROJECT_SOURCE_DIR}/tests/protocol)
  target_compile_definitions(test_cpp_wrapper_cxx${_std} PRIVATE FOVEA_EXPECT_CXX=20${_std}00L)
endforeach()

# libfovea against a hostile segment writer (issue 11).
fovea_gtest(test_hostile_segment SOURCES test_hostile_segment.cpp LIBS fovea::client rt)
target_include_directories(test_hostile_segment PRIVATE ${PROJECT_SOURCE_DIR}/tests/protocol)

# The paced-wait rules (protocol/fovea_pacing.h), on made-up times.
fovea_gtest(test_pacing SOURCES test_pacing.cpp LIBS fovea::protocol)
