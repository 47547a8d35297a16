# The recorder behind `fovea record`: a libfovea client writing XDF.
add_library(fovea_recorder STATIC recorder.cpp)
add_library(fovea::recorder ALIAS fovea_recorder)
target_link_libraries(fovea_recorder PUBLIC fovea::session_channels fovea::xdf fovea::cpp)
