fovea_gtest(xdf_codec_test SOURCES xdf_codec_test.cpp LIBS fovea::xdf)
fovea_gtest(xdf_stream_test SOURCES xdf_stream_test.cpp LIBS fovea::xdf)
# Writes and dumps XDF files for tests/python/test_xdf_pyxdf.py (pyxdf as the independent reader).
add_executable(xdf_fixture xdf_fixture.cpp)
target_link_libraries(xdf_fixture PRIVATE fovea::xdf fovea::session_channels nlohmann_json::nlohmann_json)
fovea_gtest(record_channels_test SOURCES record_channels_test.cpp LIBS fovea::session_channels)
