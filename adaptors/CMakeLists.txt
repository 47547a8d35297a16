# One folder per device driver; registry.cpp is the driver table.
add_subdirectory(synthetic)
add_subdirectory(synthetic_actuator)
add_subdirectory(iscan)
add_subdirectory(fob)
add_subdirectory(smi)
add_subdirectory(hid)
add_subdirectory(mouse)
add_subdirectory(decode)

add_library(fovea_adaptors STATIC registry.cpp)
add_library(fovea::adaptors ALIAS fovea_adaptors)
target_link_libraries(fovea_adaptors PUBLIC fovea::adaptor_api
  PRIVATE fovea_adaptor_synthetic fovea_adaptor_synthetic_actuator fovea_adaptor_iscan fovea_adaptor_fob fovea_adaptor_smi fovea_adaptor_hid fovea_adaptor_mouse)
