# Tests of daemon/. Each part lives in its own .cmake file (stages.cmake for
# the signal-processing stages; the graph/publisher tests add their own), so
# parallel work on this folder does not collide in one file.
file(GLOB _fovea_daemon_test_parts ${CMAKE_CURRENT_SOURCE_DIR}/*.cmake)
foreach(_part ${_fovea_daemon_test_parts})
  include(${_part})
endforeach()
