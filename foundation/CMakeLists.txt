# The foundation every room may include by directory-qualified path
# ("foundation/clock.h"): clock, futex, geometry, vector maths, the seqlock,
# a bounded line reader, hex digits, the PM QoS CPU latency request.
# Header-only; depends on the protocol and GLM only.
add_library(fovea_foundation INTERFACE)
add_library(fovea::foundation ALIAS fovea_foundation)
target_include_directories(fovea_foundation INTERFACE $<BUILD_INTERFACE:${PROJECT_SOURCE_DIR}>)
find_package(glm REQUIRED)
target_link_libraries(fovea_foundation INTERFACE fovea::protocol glm::glm)
