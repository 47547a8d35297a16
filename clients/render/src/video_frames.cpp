#include "video_frames.h"

#include <algorithm>

namespace fovea::render {

void yuv_to_rgb(float y, float u, float v, float* o) {
    const float c = (y - 16) / 219.0f, d = (u - 128) / 224.0f, e = (v - 128) / 224.0f;
    o[0] = std::clamp(c + 1.402f * e, 0.0f, 1.0f);
    o[1] = std::clamp(c - 0.344136f * d - 0.714136f * e, 0.0f, 1.0f);
    o[2] = std::clamp(c + 1.772f * d, 0.0f, 1.0f);
}

void decode_yuyv(const uint8_t* data, int w, int h, size_t stride, Image& out) {
    out = Image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; x += 2) {
            const uint8_t* p = data + static_cast<size_t>(y) * stride + static_cast<size_t>(x) * 2;
            yuv_to_rgb(p[0], p[1], p[3], out.at(x, y));
            if (x + 1 < w) yuv_to_rgb(p[2], p[1], p[3], out.at(x + 1, y));
        }
}

void decode_i420(const uint8_t* data, int w, int h, Image& out) {
    const size_t ys = static_cast<size_t>(w) * h, cs = static_cast<size_t>((w + 1) / 2) * ((h + 1) / 2);
    const int cw = (w + 1) / 2;
    out = Image(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const size_t c = static_cast<size_t>(y / 2) * cw + x / 2;
            yuv_to_rgb(data[static_cast<size_t>(y) * w + x], data[ys + c], data[ys + cs + c], out.at(x, y));
        }
}

} // namespace fovea::render
