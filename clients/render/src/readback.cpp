#include "readback.h"

#include <vector>

namespace fovea::render {

Image read_framebuffer(const Framebuffer& fb) {
    const int w = fb.width(), h = fb.height();
    std::vector<float> rgba(static_cast<size_t>(w) * h * 4);
    glBindFramebuffer(GL_READ_FRAMEBUFFER, fb.id());
    glReadBuffer(GL_COLOR_ATTACHMENT0);
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, w, h, GL_RGBA, GL_FLOAT, rgba.data());
    gl_check("read_framebuffer");
    Image img(w, h);
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const float* s = &rgba[(static_cast<size_t>(h - 1 - y) * w + x) * 4];
            float* d = img.at(x, y);
            d[0] = s[0];
            d[1] = s[1];
            d[2] = s[2];
        }
    return img;
}

} // namespace fovea::render
