// nlmeans.h: the NL-means filter of the blend's covariance images (kernels/nlmeans.cl,
// ALGORITHM.md §5 "NL-means"), and a plain host implementation of the same formula for tests.
//
// Images are row-major, pixel-interleaved floats: the guide u and its variance V rgb (3 per
// pixel), the filtered image `entries_per_pixel` per pixel (6 for the unique entries of a 3x3 Σ,
// 3 for a 2x2 one). Every entry of a pixel is filtered with the same weights w(p, q) >= 0, taken
// from the guide only, so images of PSD matrices stay PSD.
#pragma once

#include "host/cl/device.h"
#include "kernels/shared/core/types.h"

#include <vector>

namespace mltedit {

struct NlmOptions {
    int window_radius = 3; // 7x7 window (the paper's "filter size")
    int patch_radius = 1;  // 3x3 patches
    float k = 0.45f;       // Rousselle et al.'s k: larger k, wider weights
};

// The launch parameters; throws std::invalid_argument on sizes the kernel cannot take.
NlmParams make_nlm_params(int width, int height, int entries_per_pixel, const NlmOptions& options);

// out_p = Σ_q w(p,q) in_q / Σ_q w(p,q) on the device. Throws std::invalid_argument if a buffer's
// size does not match width, height and entries_per_pixel (1..MLT_NLM_MAX_ENTRIES).
std::vector<float> nlmeans_filter(Device& device, const cl::Program& program,
                                  const std::vector<float>& guide_rgb,
                                  const std::vector<float>& guide_var_rgb,
                                  const std::vector<float>& entries, int entries_per_pixel,
                                  int width, int height, const NlmOptions& options = {});

// The same filter on the host, in double precision, written for clarity rather than speed.
std::vector<float> nlmeans_filter_reference(const std::vector<float>& guide_rgb,
                                            const std::vector<float>& guide_var_rgb,
                                            const std::vector<float>& entries,
                                            int entries_per_pixel, int width, int height,
                                            const NlmOptions& options = {});

} // namespace mltedit
