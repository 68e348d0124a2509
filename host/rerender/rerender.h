// rerender.h: the product's main job (ALGORITHM.md §4-§5): T's image from a high-quality source
// image H_M of S (host/rerender/source_image.h) and an upload of the scenes the method runs on.
//
//   ours       step 1: two-scene difference chain (N1 mutations per pixel) -> <D>, CV = H_M + <D>;
//              step 2: two-scene chain with Q = Q0 (Y|D~| + eps) (N2) -> reuse, re-render;
//              3x3 covariance, NL-means filtered, BLUE blend of [CV, reuse, re-render].
//   rjn16      independent samples traced in S and T: [reuse, re-render], 2x2 blend.
//   rjn16-mlt  the step-2 chain with Q0 alone for all N mutations: [reuse, re-render], 2x2 blend.
//   pssmlt     T from scratch with single-scene PSSMLT (N1 + N2 mutations per pixel).
// Each method is a file of its own (host/rerender/method_*.cpp) behind the table of
// rerender_methods.h.
#pragma once

#include "host/rerender/blend.h"
#include "host/cl/device.h"
#include "host/util/image.h"
#include "host/rerender/nlmeans.h"
#include "host/render/pssmlt.h"
#include "host/upload/scene_setup.h"
#include "host/rerender/source_image.h"
#include "meshio/image_io.h"

#include <functional>
#include <map>
#include <string>
#include <vector>

namespace mltedit {

enum class RerenderMethod { Ours, Rjn16, Rjn16Mlt, Pssmlt };

// How the chains' variances are estimated (ALGORITHM.md §5): from the K batch means (default) or
// with the paper's per-sample formula, which ignores chain correlation. RJN16's independent
// samples always use per-sample statistics.
enum class VarianceMode { Batch, PerSample };

struct RerenderOptions {
    RerenderMethod method = RerenderMethod::Ours;
    double n1 = 128, n2 = 128; // mutations (samples) per pixel of steps 1 and 2; others: n1 + n2
    uint32_t seed = 0;
    bool quiet = false;
    MltOptions mlt; // chains, batches, bootstrap, p_large, p_flip (target and spp are set here)
    NlmOptions nlm;
    VarianceMode variance = VarianceMode::Batch;
    // Step 2's pixel factor adds this times the source's own standard error, sqrt(Y(Var<H>_M)),
    // to Y|D~| (ours only): step 2 then also samples where H_M is noisy, so that the re-render
    // estimate can stand in for it there. Any frozen positive factor keeps step 2 unbiased.
    // 0 by default: 0.25 (the default from 2026-12-16) lost once the chains splatted their pool
    // and large steps (README "Chains", step 2's importance: 8 seeds, relMSE higher on five of
    // the seven bench cases, by up to 9 %, and with a 512-spp source too).
    double importance_noise = 0.0;
    // Ours: step 2's pixel factor is divided by the source's brightness, Y(H_M) (3x3 blurred)
    // plus this times its mean; 0 keeps ALGORITHM.md §4's absolute factor Y|D~| + eps. Why: the
    // factor spends step 2's mutations where the change is large, which minimises the squared
    // error; a viewer, and relMSE = mean(err^2 / (ref^2 + eps)), weights pixel j's squared error
    // by about 1 / Y_j^2, and the density that minimises a weighted sum of variances
    // sum_j w_j s_j^2 / n_j is n_j ~ sqrt(w_j) s_j: the absolute one times sqrt(w_j) ~ 1 / Y_j.
    // The floor (k mean Y) keeps dark pixels from taking the whole chain: with 0.1, two of 8
    // veach-mis seeds read 1.6x the median relMSE (its black background). Any frozen positive
    // factor keeps step 2 unbiased. 0.5 by default since 2026-12-22 (README "Chains", step 2's
    // importance: relMSE 0.3 - 8.8 % lower on all seven bench cases, 8 seeds).
    double importance_relative = 0.5;
    // Russian roulette in rjn16's independent samples (the chains' is mlt.russian_roulette).
    bool rr_paths = true;
    // A time budget, snapshots or cancellation (host/render/sampling_control.h) for the whole
    // re-render; null: n1 and n2 as given. Under a deadline, n1 and n2 are ceilings and the time
    // is split between the steps in their ratio, less a reserve for the blend.
    SamplingControl* control = nullptr;
    // Called with the output so far when a snapshot is due: a valid estimate of T (during step 1
    // the CV estimate alone, then the blend of the estimates so far), with metadata
    // mltedit:split_reached.
    std::function<void(const struct RerenderOutput&)> on_snapshot;
};

// The estimates are images (the output's EXR layers); pssmlt fills final_rgb and variance only.
struct RerenderOutput {
    int width = 0, height = 0;
    RgbImage final_rgb; // the blend
    RgbImage variance;  // per channel: w^T Sigma_c w with the unfiltered Sigma
    RgbImage cv, reuse, rerender, difference; // the estimates and <D>
    RgbImage weights;                         // rgb = (w_cv, w_reuse, w_rerender)
    RgbImage importance; // rgb = the step-2 pixel factor Y|D~| + eps (replicated)
    RgbImage samples;    // rgb = step-2 chain states per pixel (replicated)
    // Per batch (rgb per pixel), for tests: H_M + <D>_k, H_M + <D2>_k, <F>_k. Every batch shares
    // H_M, so the spread of the batches excludes H_M's own noise.
    std::vector<std::vector<float>> cv_batches, reuse_batches, rerender_batches;
    std::map<std::string, double> seconds; // per stage (also as mltedit:seconds_<stage>)
    std::map<std::string, std::string> metadata;
    std::array<size_t, kBlendPathCount> blend_paths{}; // also as mltedit:blend_<path>
};

// Runs options.method. `scene` is the upload the method's table entry names (rerender_methods.h):
// a two-scene upload of (S, T) for ours, rjn16 and rjn16-mlt, T alone for pssmlt. The source must
// have the render's size. Stage times and blend paths are also written to the metadata.
RerenderOutput rerender(Device& device, const cl::Program& program, const DeviceScene& scene,
                        const SourceImage& source, const RerenderOptions& options);

// The output's EXR layers, those the method produced, in this order: the final image (""), cv,
// reuse, rerender, difference, weights, variance, importance, samples.
std::vector<ImageLayer> rerender_layers(const RerenderOutput& output);

} // namespace mltedit
