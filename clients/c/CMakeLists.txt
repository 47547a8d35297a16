# libfovea: the stable C ABI (SONAME libfovea.so.1), with pkg-config and
# CMake package files so a game links it with find_package(Fovea).
add_library(fovea_client SHARED
  src/api.cpp src/client.cpp src/decode.cpp src/error.cpp src/predict.cpp src/reader.cpp src/udp.cpp)
add_library(fovea::client ALIAS fovea_client)
set_target_properties(fovea_client PROPERTIES
  OUTPUT_NAME fovea
  VERSION ${PROJECT_VERSION}
  SOVERSION 1
  CXX_VISIBILITY_PRESET hidden
  VISIBILITY_INLINES_HIDDEN ON
  EXPORT_NAME client)
target_include_directories(fovea_client PUBLIC
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(fovea_client PUBLIC fovea::protocol PRIVATE fmt::fmt Threads::Threads rt)

include(CMakePackageConfigHelpers)
install(TARGETS fovea_client fovea_protocol EXPORT FoveaTargets
  LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
  INCLUDES DESTINATION ${CMAKE_INSTALL_INCLUDEDIR})
install(FILES include/fovea/fovea.h ${PROJECT_SOURCE_DIR}/protocol/fovea_ring.h
              ${PROJECT_SOURCE_DIR}/protocol/fovea_names.h ${PROJECT_SOURCE_DIR}/protocol/fovea_os.h
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/fovea)
install(EXPORT FoveaTargets NAMESPACE fovea:: DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fovea)
file(WRITE ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake.in
  "@PACKAGE_INIT@\ninclude(\"\${CMAKE_CURRENT_LIST_DIR}/FoveaTargets.cmake\")\n")
configure_package_config_file(${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake INSTALL_DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fovea)
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/FoveaConfigVersion.cmake
  COMPATIBILITY SameMajorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/FoveaConfigVersion.cmake
        DESTINATION ${CMAKE_INSTALL_LIBDIR}/cmake/Fovea)
# Relocatable: the prefix is found relative to the .pc file itself.
file(RELATIVE_PATH FOVEA_PC_RELATIVE_PREFIX "${CMAKE_INSTALL_FULL_LIBDIR}/pkgconfig" "${CMAKE_INSTALL_PREFIX}")
configure_file(fovea.pc.in ${CMAKE_CURRENT_BINARY_DIR}/fovea.pc @ONLY)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/fovea.pc DESTINATION ${CMAKE_INSTALL_LIBDIR}/pkgconfig)
