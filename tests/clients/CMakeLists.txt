# A C11 client process used by the end-to-end tests (built as C on purpose).
add_executable(fovea-test-c-reader c_reader.c)
set_target_properties(fovea-test-c-reader PROPERTIES C_STANDARD 11 C_EXTENSIONS OFF)
target_link_libraries(fovea-test-c-reader PRIVATE fovea::client)
