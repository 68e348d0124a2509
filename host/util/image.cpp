#include "host/util/image.h"

#include <fmt/format.h>

#include <stdexcept>

namespace mltedit {

std::vector<float> add(const std::vector<float>& a, const std::vector<float>& b) {
    if (a.size() != b.size())
        throw std::invalid_argument(
            fmt::format("add: images of {} and {} floats", a.size(), b.size()));
    std::vector<float> r(a.size());
    for (size_t i = 0; i < a.size(); ++i)
        r[i] = a[i] + b[i];
    return r;
}

RgbImage add(const RgbImage& a, const std::vector<float>& b) {
    return RgbImage{a.width, a.height, add(a.rgb, b)};
}

RgbImage replicate(const std::vector<float>& per_pixel, int width, int height) {
    RgbImage r{width, height, std::vector<float>(3 * per_pixel.size())};
    for (size_t p = 0; p < per_pixel.size(); ++p)
        r.rgb[3 * p] = r.rgb[3 * p + 1] = r.rgb[3 * p + 2] = per_pixel[p];
    return r;
}

} // namespace mltedit
