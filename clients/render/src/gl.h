// One include for OpenGL: core-profile prototypes, resolved by glvnd's
// libOpenGL for both the EGL (headless) and GLFW (window) contexts.
#pragma once
#define GL_GLEXT_PROTOTYPES 1
#include <GL/glcorearb.h>
