# Renderer tests. CPU-only tests first; GL tests render for real on Mesa
# (EGL surfaceless, llvmpipe) and need no display.
if(NOT TARGET fovea_render)
  return()
endif()

fovea_gtest(render_math_test SOURCES dof_math_test.cpp LIBS fovea_render)
fovea_gtest(render_metrics_test SOURCES metrics_test.cpp LIBS fovea_render)
fovea_gtest(render_inputs_test SOURCES gaze_script_test.cpp dem_test.cpp LIBS fovea_render)
fovea_gtest(render_lod_test SOURCES lod_test.cpp LIBS fovea_render)
fovea_gtest(render_effects_test SOURCES effects_test.cpp radiosity_test.cpp display_gaze_test.cpp LIBS fovea_render)
fovea_gtest(render_gl_test SOURCES gl_render_test.cpp gl_dof_test.cpp gl_terrain_test.cpp gl_effects_test.cpp LIBS fovea_render)
fovea_gtest(render_scanpath_test SOURCES gl_scanpath_test.cpp LIBS fovea_render)
add_dependencies(render_scanpath_test fovea-view)
# The golden test runs the real binary, so make sure it is built first.
add_dependencies(render_gl_test fovea-view)

# Needs the daemon and libfovea (built in the same tree). tests/support is
# configured after this folder, so use its header directly.
if(TARGET fovead AND TARGET fovea::client)
  fovea_gtest(render_daemon_test SOURCES daemon_gaze_test.cpp LIBS fovea_render nlohmann_json::nlohmann_json)
  target_include_directories(render_daemon_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
  add_dependencies(render_daemon_test fovead fovea-view)
  if(TARGET fovea-sim)
    add_dependencies(render_daemon_test fovea-sim)
  endif()
endif()
