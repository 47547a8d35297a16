# The adaptor interface and the helpers every driver shares.
add_library(fovea_adaptor_api INTERFACE)
add_library(fovea::adaptor_api ALIAS fovea_adaptor_api)
target_include_directories(fovea_adaptor_api INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_adaptor_api INTERFACE
  fovea::protocol fovea::foundation tomlplusplus::tomlplusplus fmt::fmt nlohmann_json::nlohmann_json)

# Transports shared by the device drivers and fovea-sim: termios serial,
# UDP, the raw device log and the recording wrappers.
add_library(fovea_transport STATIC serial_port.cpp udp_link.cpp device_log.cpp)
add_library(fovea::transport ALIAS fovea_transport)
target_link_libraries(fovea_transport PUBLIC fovea::adaptor_api)
pkg_check_modules(LIBUSB REQUIRED IMPORTED_TARGET libusb-1.0)
target_sources(fovea_transport PRIVATE usb_watch.cpp)
target_link_libraries(fovea_transport PRIVATE PkgConfig::LIBUSB)

# The open/run/retry loop fovead's device threads and fovea-sim's harness share.
add_library(fovea_device_loop STATIC device_loop.cpp)
add_library(fovea::device_loop ALIAS fovea_device_loop)
target_link_libraries(fovea_device_loop PUBLIC fovea::adaptor_api)
