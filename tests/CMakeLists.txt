# tests/ mirrors the source tree: tests/<area>/ tests <area>/. Every folder
# here with a CMakeLists.txt is picked up, so a new area needs no edit here.
include(GoogleTest)

# fovea_gtest(NAME src... LIBS lib...): one gtest binary, tests discovered by ctest.
function(fovea_gtest name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE GTest::gtest_main ${T_LIBS})
  target_compile_definitions(${name} PRIVATE
    FOVEA_SOURCE_DIR="${PROJECT_SOURCE_DIR}"
    FOVEA_SHARED_DIR="${FOVEA_SHARED_DIR}"
    FOVEA_BIN_DIR="${PROJECT_BINARY_DIR}/bin")
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 30 PROPERTIES TIMEOUT 120)
endfunction()

file(GLOB _areas LIST_DIRECTORIES true ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(_d ${_areas})
  if(IS_DIRECTORY ${_d} AND EXISTS ${_d}/CMakeLists.txt)
    add_subdirectory(${_d})
  endif()
endforeach()
