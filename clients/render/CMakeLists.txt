# fovea-view: the reference OpenGL renderer (gaze-contingent depth of field
# and terrain LOD). Headless through EGL surfaceless, windowed through GLFW.
set(OpenGL_GL_PREFERENCE GLVND)
find_package(OpenGL REQUIRED COMPONENTS OpenGL EGL)
find_package(glfw3 3.3 REQUIRED)
find_package(glm REQUIRED)
find_package(PNG REQUIRED)
find_package(nlohmann_json 3.10 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(PkgConfig REQUIRED)
pkg_check_modules(GEOGRAPHICLIB REQUIRED IMPORTED_TARGET geographiclib)

# Everything but main() lives in a static library so tests link the same code.
add_library(fovea_render STATIC
  src/accum_reference.cpp
  src/camera.cpp
  src/dem.cpp
  src/dof.cpp
  src/dof_half.cpp
  src/dof_math.cpp
  src/display_gaze.cpp
  src/eye_behaviour.cpp
  src/eye_window.cpp
  src/font5x7.cpp
  src/frame_renderer.cpp
  src/gaze_daemon.cpp
  src/gaze_source.cpp
  src/gaze_effects.cpp
  src/head_daemon.cpp
  src/head_pose.cpp
  src/gl_context.cpp
  src/gl_util.cpp
  src/image.cpp
  src/lod.cpp
  src/mesh.cpp
  src/metrics_flip.cpp
  src/metrics_ssim.cpp
  src/observer_view.cpp
  src/overlay.cpp
  src/png_io.cpp
  src/poisson_disk.cpp
  src/radiosity.cpp
  src/readback.cpp
  src/scanpath.cpp
  src/scanpath_xdf.cpp
  src/scene_room.cpp
  src/scene_terrain.cpp
  src/terrain_mesh.cpp
  src/viewer.cpp
  src/video_frames.cpp
  src/bench_dof.cpp
  src/bench_lod.cpp
  src/bench_effects.cpp
  src/scenes.cpp
  src/chroma_key.cpp
  src/self_view.cpp)
target_include_directories(fovea_render PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/src)
target_link_libraries(fovea_render PUBLIC
  OpenGL::OpenGL OpenGL::EGL glfw glm::glm PNG::PNG PkgConfig::GEOGRAPHICLIB
  nlohmann_json::nlohmann_json fovea::protocol fovea::xdf)
# GLM's headers trip -Wextra in places; treat them as system headers.
target_compile_definitions(fovea_render PUBLIC GLM_FORCE_CTOR_INIT)
if(TARGET fovea::client)
  target_link_libraries(fovea_render PUBLIC fovea::client)
  target_compile_definitions(fovea_render PRIVATE FOVEA_VIEW_HAVE_LIBFOVEA=1)
else()
  message(STATUS "fovea-view: libfovea (fovea::client) not found; --gaze daemon disabled")
endif()

add_executable(fovea-view src/main.cpp src/options.cpp)
target_link_libraries(fovea-view PRIVATE fovea_render CLI11::CLI11)
install(TARGETS fovea-view RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR} COMPONENT renderer)
