# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_mouse STATIC codec.cpp)
add_library(fovea::codec_mouse ALIAS fovea_codec_mouse)
target_include_directories(fovea_codec_mouse PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
