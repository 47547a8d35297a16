# Pure codec (shared with sim/) and the adaptor (transport + state machine).
add_library(fovea_codec_hid STATIC codec.cpp)
add_library(fovea::codec_hid ALIAS fovea_codec_hid)
target_include_directories(fovea_codec_hid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
pkg_check_modules(HIDAPI REQUIRED IMPORTED_TARGET hidapi-hidraw)
add_library(fovea_adaptor_hid STATIC hid.cpp hidraw_device.cpp hid_log.cpp)
target_include_directories(fovea_adaptor_hid PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/..)
target_link_libraries(fovea_adaptor_hid PUBLIC fovea::transport fovea::codec_hid PRIVATE PkgConfig::HIDAPI)
