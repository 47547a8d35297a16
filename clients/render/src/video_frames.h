// Pixel formats of the self view's video sources, decoded to RGB (BT.601
// limited range, as cameras and ffmpeg's yuv420p write them). Separate from
// the sources so the decoders are tested without a camera or a file.
#pragma once

#include "image.h"

#include <cstddef>
#include <cstdint>

namespace fovea::render {

// Packed 4:2:2 YUYV (V4L2_PIX_FMT_YUYV): Y0 U Y1 V per pixel pair; `stride`
// bytes per row (>= 2 * width).
void decode_yuyv(const uint8_t* data, int width, int height, size_t stride, Image& out);

// Planar 4:2:0 (YUV4MPEG2 C420*, I420): the Y plane, then U and V at half
// resolution (rounded up).
void decode_i420(const uint8_t* data, int width, int height, Image& out);

// One BT.601 limited-range YUV triple to RGB in [0,1].
void yuv_to_rgb(float y, float u, float v, float* rgb);

} // namespace fovea::render
