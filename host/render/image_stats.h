// image_stats.h: image comparisons used by `mltedit diff`, the tests and the benchmarks.
#pragma once

#include "meshio/image_io.h"

#include <cstdint>
#include <string>
#include <vector>

namespace mltedit {

struct ImageDiff {
    double mean_a[3] = {0, 0, 0}, mean_b[3] = {0, 0, 0};
    double mse = 0, rmse = 0;
    double rel_mse = 0; // mean over pixels and channels of (a - b)^2 / (b^2 + 0.01)
    // With a reference variance layer V_R in b: RMSE with the reference's own noise removed,
    // sqrt(max(0, mean((a - b)^2 - V_R))) (ALGORITHM.md §6); -1 when b has no variance layer.
    double rmse_denoised = -1;
    double b_noise = -1; // sqrt(mean V_R): the RMSE that b's own noise amounts to
    size_t pixels = 0;   // pixels compared (all, or those of the mask)
};

// The main ("") layer of a against that of b, over every pixel or, with `mask` (one byte per
// pixel), over the pixels whose byte is non-zero. Throws std::runtime_error naming both files if a
// layer is missing or the sizes differ, and naming the file and the first pixel if either image
// or b's variance layer holds a NaN or an infinity.
ImageDiff diff_images(const Image& a, const Image& b, const std::string& name_a,
                      const std::string& name_b, const std::vector<uint8_t>* mask = nullptr);

// The edited region of a re-render (the paper's "edited regions", ALGORITHM.md §6): pixels where
// a long difference render D = F - H changes the reference T by more than `threshold` of its
// luminance, Y(|D_j|) > threshold * Y(T_j) + 1e-3 * mean Y(T) (the second term keeps black pixels
// out). One byte per pixel; throws naming the files if the sizes differ.
std::vector<uint8_t> edited_region(const Image& difference, const Image& reference,
                                   double threshold, const std::string& name_d,
                                   const std::string& name_r);

// The main layer's rgb, or throws naming `name`.
const std::vector<float>& main_layer(const Image& image, const std::string& name);

} // namespace mltedit
