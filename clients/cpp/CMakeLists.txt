# Header-only C++ wrapper over the C ABI.
add_library(fovea_cpp INTERFACE)
add_library(fovea::cpp ALIAS fovea_cpp)
target_include_directories(fovea_cpp INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fovea_cpp INTERFACE fovea::client)
install(FILES include/fovea/fovea.hpp DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fovea COMPONENT dev)
