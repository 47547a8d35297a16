# The contract: a header-only C library everything else links.
add_library(fovea_protocol INTERFACE)
add_library(fovea::protocol ALIAS fovea_protocol)
target_include_directories(fovea_protocol INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}/fovea>)
install(FILES fovea_protocol.h DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fovea COMPONENT dev)
