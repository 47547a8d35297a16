# libfovea: the stable C ABI, with pkg-config and CMake package files so a
# game links it with find_package(Fovea). The SONAME's number is
# FOVEA_ABI_VERSION of fovea.h: the one place that states it.
file(STRINGS ${CMAKE_CURRENT_SOURCE_DIR}/include/fovea/fovea.h _fovea_abi_line
     REGEX "^#define FOVEA_ABI_VERSION [0-9]+$")
string(REGEX REPLACE "^#define FOVEA_ABI_VERSION ([0-9]+)$" "\\1" FOVEA_ABI_VERSION "${_fovea_abi_line}")
if(NOT FOVEA_ABI_VERSION MATCHES "^[0-9]+$")
  message(FATAL_ERROR "clients/c/include/fovea/fovea.h has no '#define FOVEA_ABI_VERSION N' line")
endif()
add_library(fovea_client SHARED
  src/api.cpp src/client.cpp src/clock_fit.cpp src/clock_sync.cpp src/command.cpp src/decode.cpp src/error.cpp
  src/layout.cpp src/predict.cpp src/reader.cpp src/seat.cpp src/sigbus_guard.cpp src/udp.cpp
  src/udp_socket.cpp src/udp_streams.cpp src/wait_file.cpp)
add_library(fovea::client ALIAS fovea_client)
set_target_properties(fovea_client PROPERTIES
  OUTPUT_NAME fovea
  VERSION ${PROJECT_VERSION}
  SOVERSION ${FOVEA_ABI_VERSION}
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  EXPORT_NAME client)
target_include_directories(fovea_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fovea_client PUBLIC fovea::protocol PRIVATE fmt::fmt Threads::Threads rt)

include(CMakePackageConfigHelpers)
install(TARGETS fovea_client fovea_protocol EXPORT FoveaTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR} COMPONENT lib NAMELINK_COMPONENT dev
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/fovea/fovea.h ${PROJECT_SOURCE_DIR}/protocol/fovea_ring.h
              ${PROJECT_SOURCE_DIR}/protocol/fovea_names.h ${PROJECT_SOURCE_DIR}/protocol/fovea_os.h ${PROJECT_SOURCE_DIR}/protocol/fovea_command.h
              ${PROJECT_SOURCE_DIR}/protocol/fovea_seat.h ${PROJECT_SOURCE_DIR}/protocol/fovea_pacing.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fovea COMPONENT dev)
install(EXPORT FoveaTargets NAMESPACE fovea:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fovea COMPONENT dev)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake.in
  "@PACKAGE_INIT@\ninclude(\"\${CMAKE_CURRENT_LIST_DIR}/FoveaTargets.cmake\")\n")
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fovea)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/FoveaConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fovea COMPONENT dev)
# Relocatable: the prefix is found relative to the .pc file itself.
file(RELATIVE_PATH FOVEA_PC_RELATIVE_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
configure_file(fovea.pc.in ${CMAKE_CURRENT_BINARY_DIR}/fovea.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fovea.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig COMPONENT dev)
