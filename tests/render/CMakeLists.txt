# Renderer tests. CPU-only tests first; GL tests render for real on Mesa
# (EGL surfaceless, llvmpipe) and need no display.
if(NOT TARGET fovea_render)
  return()
endif()

fovea_gtest(render_math_test SOURCES dof_math_test.cpp LIBS fovea_render)
fovea_gtest(render_metrics_test SOURCES metrics_test.cpp LIBS fovea_render)
fovea_gtest(render_inputs_test SOURCES gaze_script_test.cpp dem_test.cpp LIBS fovea_render)
fovea_gtest(render_lod_test SOURCES lod_test.cpp LIBS fovea_render)
fovea_gtest(render_gl_test SOURCES gl_render_test.cpp gl_dof_test.cpp gl_terrain_test.cpp LIBS fovea_render)
# The golden test runs the real binary, so make sure it is built first.
add_dependencies(render_gl_test fovea-view)
