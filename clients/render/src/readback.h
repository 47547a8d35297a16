// Reads a framebuffer's first colour attachment into an Image (top row first).
#pragma once

#include "gl_util.h"
#include "image.h"

namespace fovea::render {

Image read_framebuffer(const Framebuffer& fb);

} // namespace fovea::render
