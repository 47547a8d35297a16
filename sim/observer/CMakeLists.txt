# The observer model: ground truth for the synthetic tracker and all emulators.
add_library(fovea_observer STATIC observer.cpp head.cpp)
add_library(fovea::observer ALIAS fovea_observer)
target_include_directories(fovea_observer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_observer PUBLIC fovea::adaptor_api)
