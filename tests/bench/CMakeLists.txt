fovea_gtest(test_bench_latency_output SOURCES test_latency_output.cpp LIBS fovea_test_support)
add_dependencies(test_bench_latency_output fovea-bench-latency fovea_cli)

# make bench runs every fovea-bench-NAME program; the names come from the targets bench/ defines.
if(TARGET fovea-bench-latency)
  set(_bench_names)
  get_property(_bench_dirs DIRECTORY ${PROJECT_SOURCE_DIR}/bench PROPERTY SUBDIRECTORIES)
  foreach(_d ${PROJECT_SOURCE_DIR}/bench ${_bench_dirs})
    get_property(_targets DIRECTORY ${_d} PROPERTY BUILDSYSTEM_TARGETS)
    foreach(_t ${_targets})
      if(_t MATCHES "^fovea-bench-(.+)$")
        list(APPEND _bench_names ${CMAKE_MATCH_1})
      endif()
    endforeach()
  endforeach()
  add_test(NAME bench.make_bench_runs_every_bench
    COMMAND ${CMAKE_CURRENT_SOURCE_DIR}/make_bench.sh ${PROJECT_SOURCE_DIR} ${PROJECT_BINARY_DIR} ${_bench_names})
endif()
