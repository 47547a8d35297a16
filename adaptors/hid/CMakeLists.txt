# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_hid STATIC codec.cpp)
add_library(fovea::codec_hid ALIAS fovea_codec_hid)
target_include_directories(fovea_codec_hid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
