# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_iscan STATIC codec.cpp)
add_library(fovea::codec_iscan ALIAS fovea_codec_iscan)
target_include_directories(fovea_codec_iscan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_library(fovea_adaptor_iscan STATIC iscan.cpp)
target_include_directories(fovea_adaptor_iscan PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_adaptor_iscan PUBLIC fovea::transport fovea::codec_iscan)
