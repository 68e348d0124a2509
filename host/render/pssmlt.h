// pssmlt.h: runs the Metropolis chains of kernels/pssmlt.cl (ALGORITHM.md §3) and resolves their
// fixed-point films into per-batch images.
//
// K batches of chains run side by side in every launch; each batch has its own bootstrap pool
// (stratified over the raster), films and normalisation b-hat_k = |R| * mean(I) from its pool and
// its large steps, so the batch images X_k are independent and the variance of their mean is
// estimated from the batches (ALGORITHM.md §5, host/render/estimators.h). The splat weights use
// a b' pooled over all batches' bootstraps and fixed before the chains run; each batch image is
// corrected to first order for b-hat_k / b' (ALGORITHM.md §3.1), which keeps the batches
// independent.
#pragma once

#include "host/cl/device.h"
#include "host/render/sampling_control.h"
#include "host/upload/lane_support.h"
#include "host/upload/scene_setup.h"

#include <array>
#include <map>
#include <string>
#include <cstdint>
#include <functional>
#include <vector>

namespace mltedit {

// Large steps draw their pixel in proportion to an importance (an independence proposal,
// MltParams.large_by_importance) or uniformly:
// - Uniform: every chain uniformly (ALGORITHM.md §3.1 as written).
// - Pool: the difference chain (MLT_TARGET_DIFFERENCE) by a block map of I from its bootstrap
//   pool; the pair chain uniformly.
// - Importance (default since 2026-12-22): the difference chain so, and the pair chain by
//   `importance` where it is not constant. Once the chains splatted their bootstrap pool it won
//   on all seven bench cases (8 seeds: relMSE -1.6 to -9.7 %, region RMSE -2.7 to -23 %), and
//   step 2's block t-statistics on the glass box's caustic, heavier-tailed with it before (3 of
//   10 fresh seeds past the tests' bound against 0 uniform), read 1 of 10 against 3 of 10
//   uniform (README "Chains").
enum class LargeStepPixels { Uniform, Pool, Importance };

struct MltOptions {
    uint32_t target = MLT_TARGET_LUMINANCE;
    double spp = 16;        // mutations per pixel, all batches together
    int chains = 0;         // all batches together; 0 = default (see default_chain_count)
    int batches = 8;        // K
    int bootstrap = 0;      // N_b, all batches together; 0 = default_bootstrap_count
    float p_large = -1.0f;  // < 0: default_large_step_probability(target)
    float p_flip = 0.1f;
    // Kelemen's small-step range [s1, s2] (ALGORITHM.md §3).
    float s1 = 1.0f / 512.0f, s2 = 1.0f / 32.0f;
    // ALGORITHM.md §3.1: large steps splatted as independent samples (the balance heuristic
    // between the chain and the uniform density), and b-hat_k from the batch's large steps as
    // well as its bootstrap pool, with the first-order correction that keeps batches
    // independent. Both off: plain Kelemen with b_k from the pool alone (§3).
    bool large_step_mis = true;
    bool b_from_large_steps = true;
    // With large_step_mis: the bootstrap pool's samples are splatted too, as a third technique
    // of the same balance heuristic (uniform samples, n_b of them per batch beside the batch's
    // M mutations: lambda_B = n_b / (|R| M) joins the large steps' lambda). The pool is traced
    // anyway; on the bench cases it lowered ours' relMSE by 6 - 30 % (README, "Chains").
    bool pool_splats = true;
    // Where large steps draw their pixel (LargeStepPixels; single-scene PSSMLT's are uniform).
    LargeStepPixels large_step_pixels = LargeStepPixels::Importance;
    uint32_t burnin = 0; // mutations per chain run before the first splat
    // Russian roulette in the chains (path_sampler.h): the states then carry max_depth more
    // dimensions, one per bounce. On by default (--rr): with the eta scale it saves a fifth of
    // the time on the Cornell box and lowered ours' relMSE x time on six of the seven bench
    // cases (README, "Russian roulette").
    bool russian_roulette = true;
    // Single-scene chains (the luminance target) run eight per work-item, their proposals'
    // paths traced together in float8 lanes (kernels/pssmlt.cl's mlt_step_lanes*), where
    // lanes_chosen says so for the scene's lane kernel; else one per work-item (mlt_step). The
    // same chains and estimator, other bits. Two-scene chains always take mlt_step.
    LaneMode lanes = LaneMode::Auto;
    uint32_t seed = 0;
    bool quiet = false;
    // MLT_TARGET_PAIR: the pixel factor Y(|D~_j|) + eps of Q (one float per pixel); empty = 1.
    std::vector<float> importance;
    // Also accumulate the splats' second moments (--variance per-sample, ALGORITHM.md §5).
    bool per_sample = false;
    // A time budget, snapshots or cancellation (sampling_control.h); null: spp mutations per
    // pixel in the default launches. With a timed control, spp is the most the chains run (it
    // also sizes the chain count and the bootstrap as before).
    SamplingControl* control = nullptr;
    // Called with the result so far when a snapshot is due (MltResult's estimate at that point).
    std::function<void(const struct MltResult&)> on_snapshot;
};

struct MltStats {
    std::array<uint64_t, MLT_STAT_COUNT> counts{}; // summed MLT_STAT_* counters
    double acceptance(int proposed) const {
        return counts[proposed] ? (double)counts[proposed + 1] / counts[proposed] : 0.0;
    }
};

struct MltResult {
    int width = 0, height = 0, batches = 0;
    // Per batch k, per pixel rgb: X_k of film A (and film B for the pair target), already scaled
    // by b_k / spp_k (ALGORITHM.md §3).
    std::vector<std::vector<float>> film_a, film_b;
    std::vector<double> b; // per batch normalisation b-hat_k (pool and large steps, §3.1)
    std::vector<double> b_relvar; // per batch Var(I) / (n_k mean(I)^2): relative variance of b_k
    double b_weights = 0;         // b', the pooled bootstrap's b that the splat weights used
    // Relative standard error of the image's scale: of mean_k b-hat_k, from the per-batch sums.
    double b_relative_error() const;
    double spp_per_batch = 0;     // mutations per pixel of one batch (spp_k)
    std::vector<uint32_t> visits; // per pixel: chain states after each step, all batches
    // per_sample: per batch, MLT_MOMENTS_PER_PIXEL doubles per pixel: n = sum w, then
    // c_k^2 sum w x^2 (rgb), c_k^2 sum w y^2 (rgb), c_k^2 sum w x y (rgb), c_k = b_k / spp_k; x, y
    // the film-A and film-B splat values (so c_k sum w x is the batch image).
    std::vector<std::vector<double>> moments;
    uint64_t mutations = 0; // all batches
    int chains = 0;
    uint64_t bootstrap = 0; // the pool, all batches: --bootstrap rounded up to whole strata grids
    double pool_ess = 0;    // the pool's effective sample size per batch (mean over batches)
    double p_large = 0;     // the large steps' probability used
    bool large_by_importance = false; // large steps drew their pixel by the importance
    bool pool_splatted = false;       // the bootstrap pool's samples were splatted (pool_splats)
    MltStats stats;
    double seconds_bootstrap = 0, seconds_chains = 0;
    std::string kernel;     // the chains' kernel: mlt_step or an mlt_step_lanes*
    size_t state_bytes = 0; // device memory of chain state (sample vectors, states, stats)
};

// The default number of chains: 16384, but at least one per batch and at most one per 16
// mutations, rounded down to a multiple of the batch count.
int default_chain_count(double total_mutations, int batches);

// The difference chain's chains per batch when --chains is not given: the planned count, but no
// more than the batch's pool has effective samples, ESS = (sum I)^2 / sum I^2, and at least
// kMinChainsPerBatch (or the planned count, if lower). The starts are drawn from the pool in
// proportion to I, so chains beyond its ESS start on copies of the same few samples: on the glass
// box (ESS 190 a batch against 2048 chains) a hundred chains began on each bright caustic path and
// spread no farther in their 32 mutations, and D's RMSE fell by 45 % with 8x fewer, longer chains
// (README "Chains"). Where ESS exceeds the plan (the other bench cases' difference targets) the
// count is unchanged. Not for the luminance and pair targets: their ESS is low where the light
// itself is seen, whose paths need no exploring, and fewer chains measured worse there.
uint32_t chains_per_batch_by_pool_ess(uint32_t planned, double pool_ess);
constexpr uint32_t kMinChainsPerBatch = 64;

// The probability of a large step when --plarge is not given: 0.3 (Kelemen et al. 2002's choice)
// for the luminance and pair targets, 0.15 for the difference chain. The difference chain's
// large steps are rarely accepted (Y|C^f - C^h| is zero over most of the space), and §3.1's
// weights already count each one as an independent sample; fewer of them and more small steps
// measured better in every bench case but one (README "Chains": 12 seeds, ours' relMSE -2 .. -7.5
// %, the checkerboard +0.5 %), while a larger share (0.45 .. 0.8) lost on all seven.
float default_large_step_probability(uint32_t target);

// The default bootstrap pool, all batches together: 200000, or 8 samples per pixel where that is
// more, so that start states and b' keep pace with the image size.
int default_bootstrap_count(uint32_t pixels);

// The pool for runs that must show an image soon (--time, `mltedit session`) when --bootstrap is
// not given: half a sample per pixel, at least 16384, at most the default. Its b is rougher at
// first; b-hat_k's large-step part (ALGORITHM.md §3.1) takes over as the chains run.
int quick_bootstrap_count(uint32_t pixels);

// The integer widths of the large steps' pixel choice (MltParams.large_by_importance), cumulated:
// entry j = sum of widths 0..j, each width max(1, floor(2^31 share_j)), share_j =
// (1 - uniform_share) importance_j / sum + uniform_share / pixels, so that every pixel can be
// drawn and the total stays below 2^32 for any image mltedit accepts. Empty when the importance
// is empty, constant, or has a negative, non-finite or zero sum: then the large steps stay
// uniform.
std::vector<uint32_t> importance_pixel_cdf(const std::vector<float>& importance,
                                           double uniform_share = 0);

// The uniform share of the large steps' pixel choice in the chains (a defensive mixture): where
// the importance is low but the estimate is not, a fifth of the large steps still land as
// uniform ones would, so no part of the image is left to rare visits.
constexpr double kLargeStepUniformShare = 0.2;

// One run of the chains: check the options and size the run, allocate the device buffers,
// bootstrap (b_k and the start states), run the chains, resolve the films into MltResult.
MltResult run_mlt(Device& device, const cl::Program& program, const DeviceScene& scene,
                  const MltOptions& options);

// The chain statistics of one run into `metadata`, keys "mltedit:<prefix>...": acceptance per
// step type (large, small, and flip in two-scene mode), clamped splats, b-hat_k per batch, b' of
// the weights, and b's relative standard error (ALGORITHM.md §3.1).
void record_chain_metadata(const MltResult& r, bool two_scenes, const std::string& prefix,
                           std::map<std::string, std::string>& metadata);

struct RenderedImage;
// A whole image from film A of the chains, for the targets MLT_TARGET_LUMINANCE (single-scene
// PSSMLT) and MLT_TARGET_DIFFERENCE (the two-scene difference D = F - H): the batch mean and its
// batch-means variance, with chain statistics (acceptance rates, chains, batches, b) added to
// `metadata`. With options.control, on_snapshot gets the image so far when a snapshot is due.
RenderedImage render_mlt_image(Device& device, const cl::Program& program, const DeviceScene& scene,
                               const MltOptions& options,
                               std::map<std::string, std::string>& metadata,
                               const std::function<void(const RenderedImage&)>& on_snapshot = {});

} // namespace mltedit
