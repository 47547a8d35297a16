# `fovea lsl`: LSL outlets for chosen streams, through liblsl loaded at run time.
add_library(fovea_lsl_outlets STATIC liblsl.cpp outlets.cpp)
add_library(fovea::lsl_outlets ALIAS fovea_lsl_outlets)
target_link_libraries(fovea_lsl_outlets PUBLIC fovea::session_channels fovea::cpp PRIVATE ${CMAKE_DL_LIBS})
