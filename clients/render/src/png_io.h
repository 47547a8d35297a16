// PNG read/write through libpng's simplified API (8-bit RGB).
#pragma once

#include "image.h"

#include <string>

namespace fovea::render {

// Throws std::runtime_error naming the file and libpng's message.
void write_png(const std::string& path, const Image& img);
Image read_png(const std::string& path);

} // namespace fovea::render
