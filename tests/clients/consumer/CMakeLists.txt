# A game-like consumer of an installed libfovea: find_package(Fovea) only.
cmake_minimum_required(VERSION 3.25)
project(fovea_consumer C CXX)
find_package(Fovea 0.1 REQUIRED)
add_executable(consumer_c main.c)
target_link_libraries(consumer_c PRIVATE fovea::client)
add_executable(consumer_cpp main.cpp)
set_target_properties(consumer_cpp PROPERTIES CXX_STANDARD 20)
target_link_libraries(consumer_cpp PRIVATE fovea::client)
# The installed C++ wrapper as a C++17 game engine compiles it.
add_executable(consumer_cpp17 main.cpp)
set_target_properties(consumer_cpp17 PROPERTIES CXX_STANDARD 17 CXX_STANDARD_REQUIRED ON CXX_EXTENSIONS OFF)
target_link_libraries(consumer_cpp17 PRIVATE fovea::client)
