// image.h: the host's RGB image, the layout of every estimate, layer and source image: row-major
// from the top-left, three floats (R, G, B) per pixel, as meshio's EXR layers hold them.
//
// An RgbImage also indexes its floats like the layer it is (img[3 p + c], size(), begin/end), so
// code that walks an estimate's floats reads the same whether it holds an image or a layer.
#pragma once

#include <cmath>
#include <cstddef>
#include <vector>

namespace mltedit {

struct RgbImage {
    int width = 0, height = 0;
    std::vector<float> rgb; // 3 * width * height

    size_t pixels() const { return (size_t)width * (size_t)height; }
    float* pixel(size_t p) { return &rgb[3 * p]; }
    const float* pixel(size_t p) const { return &rgb[3 * p]; }

    size_t size() const { return rgb.size(); }
    bool empty() const { return rgb.empty(); }
    float& operator[](size_t i) { return rgb[i]; }
    float operator[](size_t i) const { return rgb[i]; }
    std::vector<float>::const_iterator begin() const { return rgb.begin(); }
    std::vector<float>::const_iterator end() const { return rgb.end(); }
};

// Rec.709 luminance (ALGORITHM.md §1), the weights of kernels/shared/core/vecmath.h's luminance().
// Written here once for the host, as doubles: luminance<float> rounds each to the very float the
// kernels use (0.2126f, ...), luminance<double> keeps them exact for the image statistics.
constexpr double kLuminanceWeights[3] = {0.2126, 0.7152, 0.0722};
static_assert((float)kLuminanceWeights[0] == 0.2126f && (float)kLuminanceWeights[1] == 0.7152f &&
                  (float)kLuminanceWeights[2] == 0.0722f,
              "the float weights must be the kernels' literals");

// Y = wr r + wg g + wb b in T's arithmetic, summed left to right.
template <class T> T luminance(T r, T g, T b) {
    return (T)kLuminanceWeights[0] * r + (T)kLuminanceWeights[1] * g + (T)kLuminanceWeights[2] * b;
}

// The luminance of pixel p of rgb floats (float arithmetic, as the kernels).
inline float pixel_luminance(const std::vector<float>& rgb, size_t p) {
    return luminance<float>(rgb[3 * p], rgb[3 * p + 1], rgb[3 * p + 2]);
}

// Y(|x|) of pixel p: the luminance of the channels' magnitudes, for signed images such as D.
inline float pixel_abs_luminance(const std::vector<float>& rgb, size_t p) {
    return luminance<float>(std::fabs(rgb[3 * p]), std::fabs(rgb[3 * p + 1]),
                            std::fabs(rgb[3 * p + 2]));
}

// a + b, float by float (sizes must match).
std::vector<float> add(const std::vector<float>& a, const std::vector<float>& b);
RgbImage add(const RgbImage& a, const std::vector<float>& b);

// One value per pixel written to all three channels (the importance and samples layers).
RgbImage replicate(const std::vector<float>& per_pixel, int width, int height);

} // namespace mltedit
