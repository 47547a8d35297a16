# The observer model: the synthetic tracker's source and the ground truth of
# every emulator in sim/ (sim depends on adaptors, never the other way).
add_library(fovea_observer STATIC observer.cpp head.cpp)
add_library(fovea::observer ALIAS fovea_observer)
target_include_directories(fovea_observer PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(fovea_observer PUBLIC fovea::foundation)
