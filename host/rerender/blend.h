// blend.h: the per-pixel blend of the estimates of the target image (ALGORITHM.md §5), as pure
// functions on host images: the best linear unbiased weights of the estimates for their
// covariance Σ (assembled in host/render/estimators.h), and the blended image with its weights.
//
// Estimates are ordered [CV, reuse, re-render] (3x3) or, for the RJN16 baselines, [reuse,
// re-render] (2x2). Σ_ab = Σ_c Cov(X_{a,c}, X_{b,c}) is summed over the 3 channels: weights shared
// by the channels that minimise wᵀΣw minimise the expected squared RGB error. Images are row-major
// and pixel-interleaved; a symmetric Σ is stored as its upper triangle, row by row:
//   3x3: Σ11 Σ12 Σ13 Σ22 Σ23 Σ33 (6 floats per pixel);  2x2: Σ11 Σ12 Σ22 (3 floats per pixel).
// Those are the entry images the NL-means filter (host/rerender/nlmeans.h) smooths before the
// blend.
#pragma once

#include "host/render/estimators.h"

#include <array>
#include <cstddef>
#include <cstdint>
#include <vector>

namespace mltedit {

// How a pixel's weights were found.
enum class BlendPath : uint8_t {
    Blue = 0, // w = Σ'⁻¹e / eᵀΣ'⁻¹e with Σ' = Σ + 1e-6 tr(Σ) I (Cholesky succeeded)
    InverseVariance = 1, // Cholesky failed or an entry is not finite: w_a ∝ 1 / Σ_aa
    FirstOnly = 2,       // tr(Σ) = 0, or no estimate with a usable variance: estimate 1 alone
    NoStep2 = 3,         // the pixel got no step-2 samples: CV alone (blend_images only)
    Inconsistent = 4,    // a step-2 estimate contradicted CV by > 5 sigma: BLUE of the rest
};
constexpr int kBlendPathCount = 5;
const char* blend_path_name(BlendPath path);

struct BlendWeights {
    std::array<double, 3> w{}; // w[0..n), sum 1; w[n..3) = 0
    BlendPath path = BlendPath::Blue;
};

// BLUE weights for the n x n (n = 2 or 3) leading block of sigma, with the fallbacks above.
// Inverse-variance weights skip estimates whose Σ_aa is negative or not finite; if some usable
// Σ_aa is 0, the estimates with Σ_aa = 0 share the weight equally.
BlendWeights blue_weights(const double sigma[3][3], int n);

struct BlendResult {
    int estimates = 0;           // n: 3 ([CV, reuse, re-render]) or 2 ([reuse, re-render])
    std::vector<float> rgb;      // Σ_a w_a estimate_a, 3 floats per pixel
    std::vector<float> weights;  // w_a, n floats per pixel, in the estimates' order
    std::vector<float> variance; // wᵀΣw per pixel, 1 float (see blend_images)
    std::vector<uint8_t> path;   // BlendPath per pixel
    std::array<size_t, kBlendPathCount> path_counts{};
};

// The 3-estimate blend. sigma: 6 floats per pixel (usually NL-means filtered). has_step2: one flag
// per pixel (0 = no step-2 samples: CV alone, weights (1, 0, 0), variance Σ11); empty = all 1.
// variance = wᵀΣw with the given (unregularised) Σ: as Σ is summed over channels, it is the sum
// over the channels of the blended estimate's per-channel variance, i.e. its expected squared RGB
// error when the estimates are unbiased.
BlendResult blend_images(const std::vector<float>& cv, const std::vector<float>& reuse,
                         const std::vector<float>& rerender, const std::vector<float>& sigma,
                         const std::vector<uint8_t>& has_step2 = {});

// The RJN16 baselines' 2-estimate blend of [reuse, re-render] with sigma of 3 floats per pixel.
BlendResult blend_images_2(const std::vector<float>& reuse, const std::vector<float>& rerender,
                           const std::vector<float>& sigma);

} // namespace mltedit
