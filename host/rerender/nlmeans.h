// nlmeans.h: the NL-means filter of the blend's covariance images (kernels/nlmeans.cl,
// ALGORITHM.md §5 "NL-means"), and a plain host implementation of the same formula for tests.
//
// Images are row-major, pixel-interleaved floats: the guide u and its variance V rgb (3 per
// pixel), the filtered image `entries_per_pixel` per pixel (6 for the unique entries of a 3x3 Σ,
// 3 for a 2x2 one). Every entry of a pixel is filtered with the same weights w(p, q) >= 0, taken
// from the guide only, so images of PSD matrices stay PSD. A pixel's neighbours contribute what
// they lend (nlm_lent_entries), the pixel itself its own entries.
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

// An outlier's entries are scaled down before they are lent to its neighbours: where a pixel's
// magnitude (its largest |entry|: for a PSD matrix its largest variance) is above this many
// times the median magnitude of its 3x3 neighbourhood, its entries are lent scaled to that bound.
// Why: one batch's outlier in one estimate (a chain's rare path) gives its pixel a variance 10^5
// and more times its neighbours'. The filter's weights come from the guide, which does not see
// that estimate, so the whole window took a share of it, and the blend turned from that estimate
// to the others across the window: on veach-mis, seed 1 of ours, the rerender estimate's
// outlier at one pixel made the blend trust CV beside it, where the source H had a firefly
// (relMSE 4.41e-3 with the filter, 1.44e-3 without it: README, Quality). The outlier keeps its
// own variance, so the blend still sees it there. With 8 batches a variance estimate beyond 16
// times its neighbourhood's median is far in the chi-square tail, so other pixels lend in full.
constexpr float kNlmOutlierRatio = 16.0f;

// What every pixel lends its neighbours (see kNlmOutlierRatio): entries scaled by
// min(1, ratio * median / magnitude); unscaled where the median is 0 (nothing to compare with)
// or the magnitude is not finite.
// Non-negative scales keep PSD matrices PSD.
std::vector<float> nlm_lent_entries(const std::vector<float>& entries, int entries_per_pixel,
                                    int width, int height);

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
