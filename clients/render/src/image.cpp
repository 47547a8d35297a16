#include "image.h"

namespace fovea::render {

double masked_mean(const std::vector<float>& map, int w, int h, const Disk& disk) {
    double sum = 0;
    size_t n = 0;
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x)
            if (disk.contains(x, y)) {
                sum += map[static_cast<size_t>(y) * w + x];
                ++n;
            }
    return n ? sum / static_cast<double>(n) : 0.0;
}

} // namespace fovea::render
