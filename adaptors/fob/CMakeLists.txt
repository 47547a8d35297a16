# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_fob STATIC codec.cpp)
add_library(fovea::codec_fob ALIAS fovea_codec_fob)
target_include_directories(fovea_codec_fob PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_library(fovea_adaptor_fob STATIC fob.cpp)
target_include_directories(fovea_adaptor_fob PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_adaptor_fob PUBLIC fovea::transport fovea::codec_fob)
