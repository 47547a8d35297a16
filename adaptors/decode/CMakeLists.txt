# `fovea decode` (gpsdecode-like): every codec, JSON out.
add_library(fovea_decode STATIC decode.cpp)
add_library(fovea::decode ALIAS fovea_decode)
target_include_directories(fovea_decode PUBLIC ${CMAKE_CURRENT_SOURCE_DIR} ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_decode PUBLIC fovea::transport fovea::codec_iscan fovea::codec_fob
  fovea::codec_smi fovea::codec_hid fovea::codec_mouse)
