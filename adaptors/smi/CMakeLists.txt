# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_smi STATIC codec.cpp)
add_library(fovea::codec_smi ALIAS fovea_codec_smi)
target_include_directories(fovea_codec_smi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
add_library(fovea_adaptor_smi STATIC smi.cpp)
target_include_directories(fovea_adaptor_smi PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_adaptor_smi PUBLIC fovea::transport fovea::codec_smi)
