#include "png_io.h"

#include <png.h>

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>

namespace fovea::render {

void write_png(const std::string& path, const Image& img) {
    std::vector<unsigned char> bytes(img.rgb.size());
    for (size_t i = 0; i < bytes.size(); ++i)
        bytes[i] = static_cast<unsigned char>(std::lround(std::clamp(img.rgb[i], 0.0f, 1.0f) * 255.0f));
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    pi.width = static_cast<png_uint_32>(img.width);
    pi.height = static_cast<png_uint_32>(img.height);
    pi.format = PNG_FORMAT_RGB;
    if (!png_image_write_to_file(&pi, path.c_str(), 0, bytes.data(), 0, nullptr))
        throw std::runtime_error("cannot write PNG " + path + ": " + pi.message);
}

Image read_png(const std::string& path) {
    png_image pi;
    std::memset(&pi, 0, sizeof pi);
    pi.version = PNG_IMAGE_VERSION;
    if (!png_image_begin_read_from_file(&pi, path.c_str()))
        throw std::runtime_error("cannot read PNG " + path + ": " + pi.message);
    // Bound the allocation: golden images and bench outputs are small.
    if (pi.width == 0 || pi.height == 0 || pi.width > 8192 || pi.height > 8192) {
        png_image_free(&pi);
        throw std::runtime_error("PNG " + path + " has an unsupported size");
    }
    pi.format = PNG_FORMAT_RGB;
    std::vector<unsigned char> bytes(PNG_IMAGE_SIZE(pi));
    if (!png_image_finish_read(&pi, nullptr, bytes.data(), 0, nullptr))
        throw std::runtime_error("cannot decode PNG " + path + ": " + pi.message);
    Image img(static_cast<int>(pi.width), static_cast<int>(pi.height));
    for (size_t i = 0; i < bytes.size(); ++i) img.rgb[i] = bytes[i] / 255.0f;
    return img;
}

} // namespace fovea::render
