# One folder per device driver (fovea_add_driver), one line each in
# drivers.def; registry.cpp turns that list into the driver table.
include(${PROJECT_SOURCE_DIR}/cmake/FoveaDriver.cmake)
add_subdirectory(synthetic)
add_subdirectory(synthetic_actuator)
add_subdirectory(iscan)
add_subdirectory(fob)
add_subdirectory(smi)
add_subdirectory(hid)
add_subdirectory(mouse)
add_subdirectory(skeleton)
add_subdirectory(seat)
add_subdirectory(decode)

get_property(_drivers GLOBAL PROPERTY FOVEA_DRIVER_TARGETS)
add_library(fovea_adaptors STATIC registry.cpp)
add_library(fovea::adaptors ALIAS fovea_adaptors)
target_include_directories(fovea_adaptors PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_adaptors PUBLIC fovea::adaptor_api PRIVATE ${_drivers})
