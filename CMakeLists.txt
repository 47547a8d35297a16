cmake_minimum_required(VERSION 3.25)
project(Fovea VERSION 0.1.0 LANGUAGES C CXX
        DESCRIPTION "Eye-tracking middleware daemon for gaze-contingent VR labs")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_C_STANDARD 11)
set(CMAKE_C_STANDARD_REQUIRED ON)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/bin)
set(CMAKE_LIBRARY_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR}/lib)

option(FOVEA_WERROR "Treat warnings as errors (on in the test build)" ON)
option(FOVEA_BUILD_TESTS "Build the test suite" ON)
option(FOVEA_BUILD_RENDERER "Build the OpenGL reference renderer" ON)

# ccache (from the bootstrap) makes rebuilds in fresh clones and worktrees cheap.
find_program(FOVEA_CCACHE ccache)
if(FOVEA_CCACHE AND NOT CMAKE_CXX_COMPILER_LAUNCHER)
  set(CMAKE_C_COMPILER_LAUNCHER ${FOVEA_CCACHE})
  set(CMAKE_CXX_COMPILER_LAUNCHER ${FOVEA_CCACHE})
endif()

add_compile_options(-Wall -Wextra)
if(FOVEA_WERROR)
  add_compile_options(-Werror)
endif()

include(GNUInstallDirs)
find_package(PkgConfig REQUIRED)
find_package(Threads REQUIRED)
find_package(tomlplusplus REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(fmt REQUIRED)
find_package(CLI11 REQUIRED)

# Where the Python venv and the shared data live, for tests.
set(FOVEA_VENV_PYTHON ${PROJECT_BINARY_DIR}/venv/bin/python)
get_filename_component(FOVEA_SHARED_DIR ${PROJECT_SOURCE_DIR}/../shared ABSOLUTE)

# Order matters only where one folder uses another's targets: protocol first,
# then the foundation, the client library, the adaptors, the daemon, and everything above.
add_subdirectory(protocol)
add_subdirectory(foundation)
add_subdirectory(adaptors/common)
add_subdirectory(adaptors/synthetic/observer)
add_subdirectory(clients/c)
add_subdirectory(clients/cpp)
add_subdirectory(adaptors)
add_subdirectory(daemon)
add_subdirectory(sessions)
if(EXISTS ${PROJECT_SOURCE_DIR}/sim/CMakeLists.txt)
  add_subdirectory(sim)
endif()
add_subdirectory(clients/cli)
if(FOVEA_BUILD_RENDERER AND EXISTS ${PROJECT_SOURCE_DIR}/clients/render/CMakeLists.txt)
  add_subdirectory(clients/render)
endif()
if(EXISTS ${PROJECT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
# Units, sysusers/tmpfiles/udev, the default configuration, man pages, Python client.
include(packaging/cmake/FoveaService.cmake)
if(FOVEA_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
