# The daemon's Segment: its stream table API, and a host program that lays out
# a 1.1 segment for the Python tests (protocol 1.0's client reads it).
fovea_gtest(test_segment SOURCES ${CMAKE_CURRENT_LIST_DIR}/segment_test.cpp LIBS fovead_core fovea::client)
add_executable(fovea-test-segment-host ${CMAKE_CURRENT_LIST_DIR}/segment_host.cpp)
target_link_libraries(fovea-test-segment-host PRIVATE fovead_core)
fovea_gtest(test_wait_counting SOURCES ${CMAKE_CURRENT_LIST_DIR}/wait_counting_test.cpp LIBS fovead_core fovea::client)
fovea_gtest(test_paced_wait SOURCES ${CMAKE_CURRENT_LIST_DIR}/paced_wait_test.cpp LIBS fovead_core fovea::client)
