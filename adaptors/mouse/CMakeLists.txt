# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_mouse STATIC codec.cpp)
add_library(fovea::codec_mouse ALIAS fovea_codec_mouse)
target_include_directories(fovea_codec_mouse PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_library(fovea_adaptor_mouse STATIC mouse.cpp)
target_include_directories(fovea_adaptor_mouse PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_adaptor_mouse PUBLIC fovea::transport fovea::codec_mouse)
