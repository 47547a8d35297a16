# A C11 client process used by the end-to-end tests (built as C on purpose).
add_executable(fovea-test-c-reader c_reader.c)
set_target_properties(fovea-test-c-reader PROPERTIES C_STANDARD 11 C_EXTENSIONS OFF)
target_link_libraries(fovea-test-c-reader PRIVATE fovea::client)

# libfovea as a game links it: installed, found with find_package(Fovea) and with pkg-config.
add_test(NAME clients.install_and_consume
  COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/install_consumer.sh ${PROJECT_BINARY_DIR} ${PROJECT_SOURCE_DIR})
set_tests_properties(clients.install_and_consume PROPERTIES TIMEOUT 120)
