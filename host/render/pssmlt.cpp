#include "host/render/pssmlt.h"

#include "host/cl/device_memory.h"
#include "host/cl/kernel_program.h"
#include "host/render/estimators.h"
#include "host/render/path_tracer.h"
#include "host/render/start_states.h"
#include "host/util/progress.h"
#include "host/util/world.h"
#include "kernels/shared/core/rng.h"
#include "kernels/shared/integrator/mlt_chain.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>
#include <cmath>

namespace mltedit {
namespace {

using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point t0) {
    return std::chrono::duration<double>(Clock::now() - t0).count();
}

template <class T> cl::Buffer device_buffer(Device& device, size_t count, size_t& bytes) {
    size_t size = std::max<size_t>(count, 1) * sizeof(T);
    bytes += size;
    try {
        cl::Buffer b(device.context(), CL_MEM_READ_WRITE, size);
        device.queue().enqueueFillBuffer(b, (cl_uchar)0, 0, size);
        return b;
    } catch (const cl::Error& e) {
        throw OpenClError(fmt::format("{}: cannot allocate {} bytes for the Markov chains: {}",
                                      device.description(), size, cl_error_name(e.err())));
    }
}

} // namespace

int default_chain_count(double total_mutations, int batches) {
    double c = std::min(16384.0, std::floor(total_mutations / 16.0));
    int chains = (int)std::max(c, (double)batches);
    return std::max(batches, chains / batches * batches);
}

float default_large_step_probability(uint32_t target) {
    return target == MLT_TARGET_DIFFERENCE ? 0.15f : 0.3f;
}

uint32_t chains_per_batch_by_pool_ess(uint32_t planned, double pool_ess) {
    if (!(pool_ess > 0)) return planned; // an all-zero pool: the starts are uniform anyway
    const double cap = std::max((double)kMinChainsPerBatch, std::ceil(pool_ess));
    return (uint32_t)std::min((double)planned, cap);
}

int default_bootstrap_count(uint32_t pixels) {
    return (int)std::min<uint64_t>(1u << 30, std::max<uint64_t>(200000, 8ull * pixels));
}

int quick_bootstrap_count(uint32_t pixels) {
    return std::min(default_bootstrap_count(pixels), (int)std::max<uint32_t>(16384, pixels / 2));
}

std::vector<uint32_t> importance_pixel_cdf(const std::vector<float>& importance,
                                           double uniform_share) {
    if (importance.empty()) return {};
    double sum = 0;
    bool constant = true;
    for (float w : importance) {
        if (!std::isfinite(w) || w < 0) return {};
        sum += w;
        constant = constant && w == importance[0];
    }
    if (constant || !(sum > 0)) return {};
    // At most 2^31 + pixels < 2^32 in all: --resolution allows at most 715 827 882 pixels.
    const double one = std::ldexp(1.0, 31), n = (double)importance.size();
    const double s = std::clamp(uniform_share, 0.0, 1.0);
    std::vector<uint32_t> cdf(importance.size());
    uint64_t total = 0;
    for (size_t j = 0; j < importance.size(); ++j) {
        const double share = (1 - s) * importance[j] / sum + s / n;
        total += std::max<uint64_t>(1, (uint64_t)std::floor(share * one));
        if (total > 0xffffffffull)
            throw std::invalid_argument("the importance image has too many pixels for a pixel CDF");
        cdf[j] = (uint32_t)total;
    }
    return cdf;
}

double MltResult::b_relative_error() const {
    if (b_relvar.empty()) return 0;
    double sum = 0;
    for (double v : b_relvar)
        sum += v;
    return std::sqrt(sum) / (double)b_relvar.size();
}

namespace {

// Under a time budget, the most weight the pool can get: the chains stop at this many times the
// mutations the budget was expected to allow (ChainRun::cap_timed_run). Far above any error of
// that expectation, so that the cap never ends a run early in practice: with a cap of 8x, a first
// run whose kernel compile fell inside the pool's time stopped step 1 at 1 spp of a 3-s budget.
constexpr double kMaxPoolWeight = 1024.0;

// The device memory of one run: chain state (counted in MltResult::state_bytes) and the films.
struct ChainBuffers {
    cl::Buffer importance, pixel_cdf, targets, pool_pixels, pool_c, start, u_cur, u_prop, states,
        stats, film_a, film_b, film_s, visits, moments;
};

// One run of the K batches of chains (ALGORITHM.md §3), in the order run_mlt calls its steps.
struct ChainRun {
    ChainRun(Device& d, const cl::Program& pr, const DeviceScene& s, const MltOptions& opt)
        : device(d), program(pr), scene(s), o(opt) {}

    Device& device;
    const cl::Program& program;
    const DeviceScene& scene;
    const MltOptions& o;
    uint32_t pixels = 0, dims = 0, cpb = 0, mpc = 0, boot = 0; // cpb, mpc: per batch, per chain
    float p_large = 0;                                         // o.p_large, or the target's default
    int K = 0, chains = 0;
    bool pair = false;
    MltParams p{};
    std::vector<double> pool_sum; // per batch, over its bootstrap pool
    // Pooled over all batches' pools, per sample: Var(I) (what a large step's I has) and the
    // stratified pool's variance (collapsed strata, from pairs of neighbouring tiles), for the
    // weights of b-hat_k (estimate_b), and mean(I). var_large: a large step's, of I / q, which
    // is var_iid for uniform large steps (q = 1).
    double var_iid = 0, var_stratified = 0, pool_mean = 0, var_large = 0;
    std::vector<uint32_t> pixel_cdf; // importance_pixel_cdf, when the large steps use it
    ChainBuffers buf;
    MltResult res;

    void plan();
    void allocate();
    void bootstrap();
    void run();
    // The result after `splat_mutations` mutations per chain (those after the burn-in): the
    // films and b-hat_k as they stand, a valid estimate at any launch boundary. `last`: no
    // mutation follows (the pool's weight is then corrected for good, pool_splat).
    MltResult resolve(uint32_t splat_mutations, bool last);

    uint32_t splatted = 0; // mutations per chain run after the burn-in
    // Under a time budget (cap_timed_run): the mutations expected in it, all chains together,
    // which the pool's weight lambda_B assumes (0: mpc per chain, the plan), and the most the
    // chains may then run, kMaxPoolWeight times that.
    double expected_mutations = 0;
    uint64_t mutation_cap = 0; // 0: none

  private:
    MltParams with_share(size_t n, size_t& mine) const;
    void size_chains(uint32_t chains_per_batch);
    void resize_chains(uint32_t chains_per_batch); // after the plan: sizes, params, result
    void cap_timed_run(double pool_seconds);
    void fill_params();
    void record_chain_sizes();
    std::vector<uint32_t> choose_starts(const std::vector<float>& pool,
                                        const std::vector<uint32_t>& pool_pixels);
    void pool_pixel_map(const std::vector<float>& pool, const std::vector<uint32_t>& pool_pixels);
    void use_pixel_cdf();
    void run_start(cl_uint init, size_t n); // mlt_start: the pool (init 0) or the starts (1)
    void pool_splat(float weight, bool first);
    void flush(float sign, bool count);
    double lambda_mpc() const {
        return expected_mutations > 0 ? expected_mutations / chains : (double)mpc;
    }
    void estimate_b(const std::vector<uint32_t>& counts, MltResult& r);
    void resolve_films(const std::vector<uint32_t>& counts, MltResult& r);
    void resolve_moments(MltResult& r);
};

// Checks the options and sizes the run: chains, mutations per chain, bootstrap pool.
void ChainRun::plan() {
    if (o.batches < 1) throw std::invalid_argument("--batches must be at least 1");
    if (!(o.spp > 0)) throw std::invalid_argument("--spp must be positive");
    p_large = o.p_large < 0 ? default_large_step_probability(o.target) : o.p_large;
    if (!(p_large >= 0 && p_large <= 1 && o.p_flip >= 0 && o.p_flip <= 1))
        throw std::invalid_argument("--plarge and --pflip must lie in [0, 1]");
    if (!(o.s1 > 0 && o.s1 <= o.s2 && o.s2 < 1))
        throw std::invalid_argument("--step-range S1:S2 needs 0 < S1 <= S2 < 1");
    const SceneInfo& info = scene.info;
    pixels = info.width * info.height;
    dims = MLT_NUM_DIMS_RR(info.max_depth, o.russian_roulette);
    K = o.batches;
    chains = o.chains > 0 ? o.chains : default_chain_count(o.spp * pixels, K);
    if (chains % K != 0)
        throw std::invalid_argument(
            fmt::format("--chains {} is not a multiple of --batches {}", chains, K));
    size_chains((uint32_t)(chains / K));
    // The pool of each batch is stratified over a strata_w x strata_h grid of the image with at
    // least as many tiles as it has samples (at most one per pixel), then rounded up to whole
    // grids. The grid is rounded up, not down: a grid just short of the share would double the
    // pool (12 432 tiles for a share of 12 500 at 128x128 made it 24 864, 0.27 s per step).
    const int pool = o.bootstrap > 0 ? o.bootstrap : default_bootstrap_count(pixels);
    const uint32_t want = (uint32_t)std::max(1, pool / K);
    const double W = info.width, H = info.height;
    p.strata_w = (uint32_t)std::clamp(std::ceil(std::sqrt(want * W / H)), 1.0, W);
    p.strata_h = (uint32_t)std::clamp(std::ceil((double)want / p.strata_w), 1.0, H);
    const uint32_t grid = p.strata_w * p.strata_h;
    boot = (want + grid - 1) / grid * grid;
    if (!o.importance.empty() && o.importance.size() != pixels)
        throw std::invalid_argument("importance image has the wrong size");
    pair = o.target == MLT_TARGET_PAIR;
    if (pair && o.large_step_pixels == LargeStepPixels::Importance)
        pixel_cdf = importance_pixel_cdf(o.importance, kLargeStepUniformShare);
    fill_params();
}

// cpb chains per batch and the mutations per chain that give spp per pixel.
void ChainRun::size_chains(uint32_t chains_per_batch) {
    cpb = chains_per_batch;
    chains = (int)cpb * K;
    // Draws of a chain's counter stream per mutation (mlt_step), at most: one per coordinate
    // (mlt_mutate_all and mlt_uniform_all take one per two, mlt_group_draws), the step kind, the
    // scene or flip, the acceptance, and one spare.
    const double draws = dims + 4.0;
    const double stream_limit = std::floor(4294967295.0 / draws);
    // Under a time budget spp is a ceiling: one the streams cannot hold is lowered to theirs.
    const double planned = std::ceil(o.spp * pixels / chains);
    mpc = (uint32_t)(o.control && o.control->timed() ? std::min(planned, stream_limit) : planned);
    // Under a time budget, the mutations the budget is expected to allow (cap_timed_run).
    if (mutation_cap > 0)
        mpc = std::max<uint32_t>(1, std::min<uint64_t>(mpc, mutation_cap / chains));
    if ((double)mpc * draws >= 4294967296.0)
        throw std::invalid_argument(fmt::format(
            "{} mutations per chain exceed one chain's random stream: use more --chains", mpc));
}

// A new size once the plan is made (the pool's ESS, a time budget's expectation): the sizes, the
// kernels' parameters that follow from them, and the sizes the result reports. The buffers were
// sized for the plan, which is at least as large.
void ChainRun::resize_chains(uint32_t chains_per_batch) {
    size_chains(chains_per_batch);
    fill_params();
    record_chain_sizes();
}

// The kernels' parameters, with the fixed-point scales the sizes allow.
void ChainRun::fill_params() {
    p.seed = o.seed;
    p.target = o.target;
    p.dims = dims;
    p.chains = (uint32_t)chains;
    p.chains_per_batch = cpb;
    p.bootstrap_per_batch = boot;
    p.pixels = pixels;
    p.p_large = p_large;
    p.p_flip = o.p_flip;
    p.s1 = o.s1;
    p.s2 = o.s2;
    p.splat = 1;
    // Splat components per unit weight are bounded by 2 / 0.0722 < 32 (mlt_chain.h, clamped
    // there), and the weights of one mutation's splats sum to at most 2 (a + 1 for a large step,
    // §3.1). So |film| <= (2 * cpb * mpc + pool weight * boot) * 32 * scale, kept below 2^62.
    p.splat_bound = 32.0f;
    p.pool_splat = o.pool_splats && o.large_step_mis && p_large > 0 ? 1u : 0u;
    // The pool adds boot splats of weight at most 1, or mpc / lambda_mpc() <= kMaxPoolWeight under
    // a time budget.
    const double pool_weight = expected_mutations > 0 ? (double)mpc / lambda_mpc() : 1.0;
    double max_scale =
        std::ldexp(1.0, 62) / ((2.0 * cpb * (double)mpc + pool_weight * boot) * p.splat_bound);
    p.fixed_scale = (float)std::ldexp(1.0, std::min(40, (int)std::floor(std::log2(max_scale))));
    // Moments are bounded by splat_bound^2 per unit weight (mlt_splat_moments).
    double max_moment_scale = max_scale / p.splat_bound;
    p.per_sample = o.per_sample ? 1u : 0u;
    p.moment_scale =
        (float)std::ldexp(1.0, std::min(40, (int)std::floor(std::log2(max_moment_scale))));
}

void ChainRun::allocate() {
    const size_t film_len = (size_t)K * pixels * 3;
    const size_t film_s_len = o.large_step_mis && p_large > 0 ? film_len * (pair ? 2 : 1) : 1;
    const size_t moments_len = o.per_sample ? (size_t)K * pixels * MLT_MOMENTS_PER_PIXEL : 1;
    const size_t u_len = (size_t)chains * dims;
    const size_t film_bytes = film_len * sizeof(cl_long);
    check_device_memory(
        device,
        fmt::format("{} Markov chains in {} batches on a {}x{} image", chains, K, scene.info.width,
                    scene.info.height),
        {{"the batch films", film_bytes},
         {"the second film of the pair", pair ? film_bytes : 0},
         {"the large-step sensitivity film", film_s_len * sizeof(cl_long)},
         {"the per-sample moments", moments_len * sizeof(cl_long)},
         {"the primary samples", 2 * u_len * sizeof(float)},
         {"the chain states", (size_t)chains * sizeof(ChainState)},
         {"the bootstrap pool", (size_t)K * boot * (sizeof(float) + sizeof(uint32_t))},
         {"the pool's contributions (--pool-splats on)",
          p.pool_splat ? (size_t)K * boot * 6 * sizeof(float) : 0},
         {"the importance, its pixel CDF and visits",
          pixels * (sizeof(float) + 2 * sizeof(uint32_t))}},
        "a smaller --resolution, fewer --batches (each has its films)");
    size_t bytes = 0, state_bytes = 0;
    buf.importance = device_buffer<float>(device, pixels, bytes);
    std::vector<float> imp = o.importance.empty() ? std::vector<float>(pixels, 1.0f) : o.importance;
    device.queue().enqueueWriteBuffer(buf.importance, CL_TRUE, 0, pixels * sizeof(float),
                                      imp.data());
    buf.pixel_cdf = device_buffer<uint32_t>(device, pixels, bytes);
    use_pixel_cdf();
    buf.targets = device_buffer<float>(device, (size_t)K * boot, bytes);
    buf.pool_pixels = device_buffer<uint32_t>(device, (size_t)K * boot, bytes);
    buf.pool_c = device_buffer<float>(device, p.pool_splat ? (size_t)K * boot * 6 : 1, bytes);
    buf.start = device_buffer<uint32_t>(device, chains, state_bytes);
    buf.u_cur = device_buffer<float>(device, u_len, state_bytes);
    buf.u_prop = device_buffer<float>(device, u_len, state_bytes);
    buf.states = device_buffer<ChainState>(device, chains, state_bytes);
    buf.stats = device_buffer<uint32_t>(device, (size_t)chains * MLT_STAT_COUNT, state_bytes);
    buf.film_a = device_buffer<cl_long>(device, film_len, bytes);
    buf.film_b = device_buffer<cl_long>(device, pair ? film_len : 1, bytes);
    buf.film_s = device_buffer<cl_long>(device, film_s_len, bytes);
    buf.visits = device_buffer<uint32_t>(device, pixels, bytes);
    buf.moments = device_buffer<cl_long>(device, moments_len, bytes);
    res.width = (int)scene.info.width;
    res.height = (int)scene.info.height;
    res.batches = K;
    res.bootstrap = (uint64_t)K * boot;
    res.p_large = p_large;
    res.state_bytes = state_bytes;
    record_chain_sizes();
}

void ChainRun::record_chain_sizes() {
    res.chains = chains;
    res.spp_per_batch = (double)cpb * mpc / pixels;
    res.mutations = (uint64_t)chains * mpc;
}

// The large steps draw their pixel by pixel_cdf from here on, when it is not empty: on the
// device, in the kernels' parameters and in the result.
void ChainRun::use_pixel_cdf() {
    p.large_by_importance = pixel_cdf.empty() ? 0u : 1u;
    res.large_by_importance = !pixel_cdf.empty();
    if (!pixel_cdf.empty())
        device.queue().enqueueWriteBuffer(buf.pixel_cdf, CL_TRUE, 0,
                                          pixel_cdf.size() * sizeof(uint32_t), pixel_cdf.data());
}

// Per batch k: b_k = |R| mean(I) over its pool, and each chain's start drawn from the pool in
// proportion to I (ALGORITHM.md §3). |R|: forget it and the image is half-scale.
std::vector<uint32_t> ChainRun::choose_starts(const std::vector<float>& pool,
                                              const std::vector<uint32_t>& pool_pixels) {
    const double R = scene.info.num_scenes;
    pool_sum.assign(K, 0);
    double all = 0, all2 = 0, pairs = 0, ess = 0;
    for (int k = 0; k < K; ++k) {
        double sum = 0, sum2 = 0;
        for (uint32_t i = 0; i < boot; ++i) {
            double v = pool[(size_t)k * boot + i];
            sum += v;
            sum2 += v * v;
        }
        pool_sum[k] = sum;
        all += sum;
        all2 += sum2;
        ess += sum2 > 0 ? sum * sum / sum2 / K : 0.0;
        // Samples 2m and 2m + 1 lie in neighbouring tiles: E (I_a - I_b)^2 >= Var_a + Var_b.
        for (uint32_t i = 0; i + 1 < boot; i += 2) {
            double d = (double)pool[(size_t)k * boot + i] - pool[(size_t)k * boot + i + 1];
            pairs += d * d;
        }
    }
    res.pool_ess = ess;
    // The difference chain's count from the pool's ESS (chains_per_batch_by_pool_ess), before
    // any chain runs: the buffers were sized for the plan, which is at least as many.
    if (o.chains <= 0 && o.target == MLT_TARGET_DIFFERENCE) {
        resize_chains(chains_per_batch_by_pool_ess(cpb, ess));
    }
    // Systematic draws along the tiles' Morton order (start_states.h), one offset per batch: the
    // batches stay independent, and each sample's expected number of chains is that of
    // independent draws in proportion to I.
    std::vector<uint32_t> start_index(chains);
    const std::vector<uint32_t> order = pool_tile_order(boot, p.strata_w, p.strata_h);
    for (int k = 0; k < K; ++k) {
        const double u = hash_uniform(rng_key(MLT_RNG_START, o.seed, (uint)k, 0u), 0u);
        std::vector<uint32_t> drawn = systematic_resample(&pool[(size_t)k * boot], order, cpb, u);
        std::copy(drawn.begin(), drawn.end(), start_index.begin() + (size_t)k * cpb);
    }
    // b' of the splat weights, fixed before the chains run: the pooled bootstrap of all batches
    // (ALGORITHM.md §3.1, rule 1). lambda b' = (p_large / |R|) b' = p_large mean(I).
    const double n_all = (double)K * boot;
    pool_mean = all / n_all;
    res.b_weights = R * pool_mean;
    var_iid = std::max(0.0, all2 / n_all - pool_mean * pool_mean);
    var_stratified = pairs / n_all;
    var_large = var_iid;
    if (!pixel_cdf.empty()) {
        // Var(I / q) under the large steps' density q = E_uniform[I^2 / q] - mean(I)^2, from
        // the uniform pool and each sample's q_j.
        double s = 0;
        for (size_t i = 0; i < pool.size(); ++i)
            s += (double)pool[i] * pool[i] /
                 mlt_pixel_density(pixel_cdf.data(), pixels, pool_pixels[i]);
        var_large = std::max(0.0, s / n_all - pool_mean * pool_mean);
    }
    p.lambda_b = o.large_step_mis ? (float)(p_large * all / ((double)K * boot)) : 0.0f;
    if (p.pool_splat && p.lambda_b > 0.0f)
        p.lambda_boot = (float)((double)boot / ((double)cpb * lambda_mpc()) * pool_mean);
    return start_index;
}

// The difference chain's large steps by a map of I built from the pool itself: per block of B x B
// pixels, with about 64 pool samples a block, the pool's mean I there (mixed with
// kLargeStepUniformShare of uniform, so that every pixel is drawn often enough). Y|C^f - C^h| is
// zero over most of an image whose edit is small, where uniform large steps are rejected
// (accepted 0.9 % of the time on veach-mis): drawn by the map they land where the difference is.
// Shared by all batches and fixed before they run: given the map, each batch's chain is a valid
// MCMC and its estimate unbiased (§3.1 with the large-step density lambda q), and the batches stay
// independent.
void ChainRun::pool_pixel_map(const std::vector<float>& pool,
                              const std::vector<uint32_t>& pool_pixels) {
    const uint32_t W = scene.info.width, H = scene.info.height;
    const uint32_t B =
        (uint32_t)std::clamp(std::ceil(std::sqrt(64.0 * pixels / std::max<size_t>(1, pool.size()))),
                             1.0, (double)std::max(W, H));
    const uint32_t bw = (W + B - 1) / B, bh = (H + B - 1) / B;
    auto block_of = [&](uint32_t j) { return (size_t)(j / W / B) * bw + (j % W) / B; };
    std::vector<double> sum((size_t)bw * bh, 0.0), count((size_t)bw * bh, 0.0);
    for (size_t i = 0; i < pool.size(); ++i) {
        sum[block_of(pool_pixels[i])] += pool[i];
        count[block_of(pool_pixels[i])] += 1;
    }
    std::vector<float> w(pixels);
    for (uint32_t j = 0; j < pixels; ++j) {
        const size_t b = block_of(j);
        w[j] = (float)(count[b] > 0 ? sum[b] / count[b] : 0.0);
    }
    pixel_cdf = importance_pixel_cdf(w, kLargeStepUniformShare);
    use_pixel_cdf();
}

// p with this rank's share of n work-items as its launch range (host/util/world.h; the whole of
// them in one process), and the share's size in `mine`. A copy: p's own range is never set, so
// one kernel's range cannot leak into another's launches (a snapshot's pool splat, over the
// pool's K * boot work-items, once did into the chain launches after it, which then ran chains
// past the last and splatted outside the films).
MltParams ChainRun::with_share(size_t n, size_t& mine) const {
    auto [first, last] = world::share(n);
    MltParams q = p;
    q.first = (uint)first;
    q.last = (uint)last;
    mine = last - first;
    return q;
}

// mlt_start over this rank's share of n work-items: init 0, the pool's I values into
// buf.targets and their pixels into buf.pool_pixels; init 1, the chains' start states from
// buf.start.
void ChainRun::run_start(cl_uint init, size_t n) {
    size_t mine = 0;
    const MltParams q = with_share(n, mine);
    cl::Kernel k(program, "mlt_start");
    KernelArgs(k)
        .scene(scene)
        .value(q)
        .value<cl_uint>(init)
        .buffer<float>(buf.importance)
        .buffer<uint32_t>(buf.start)
        .buffer<float>(buf.targets)
        .buffer<uint32_t>(buf.pool_pixels)
        .buffer<float>(buf.pool_c)
        .buffer<float>(buf.u_cur)
        .buffer<ChainState>(buf.states)
        .done();
    if (mine > 0) run_kernel_1d(device, k, mine);
}

// Under a time budget the spp is a ceiling (65 536 per pixel without --spp) that the chains never
// reach, and the pool's weight in the balance heuristic, lambda_B = n_b / (|R| M), would use it:
// the pool would count for almost nothing. So lambda_B assumes the mutations the budget is
// expected to allow, from the pool's own rate (a pool sample is traced as a mutation is; a small
// pool's launch overhead makes this an underestimate). Whatever the chains then run, resolve
// gives the pool the weight m / expected, which keeps the estimate unbiased (a wrong expectation
// only makes the weights less than optimal); the chains stop at kMaxPoolWeight times the
// expectation, so that weight and the films' fixed-point range stay bounded. Single process only
// (MPI refuses clocks).
void ChainRun::cap_timed_run(double pool_seconds) {
    if (!(o.control && o.control->timed()) || !p.pool_splat || !(pool_seconds > 0)) return;
    const double rate = (double)K * boot / pool_seconds;
    const double expected = rate * std::max(0.0, o.control->seconds_left());
    expected_mutations = std::clamp(expected, (double)chains, (double)mpc * chains);
    mutation_cap = (uint64_t)std::min(1e18, std::ceil(kMaxPoolWeight * expected_mutations));
    resize_chains(cpb);
}

// The pool's samples into the films (mlt_pool_splat), each with weight `weight`; clamped splats
// are counted on the `first` splat only.
void ChainRun::pool_splat(float weight, bool first) {
    size_t mine = 0;
    const MltParams q = with_share((size_t)K * boot, mine);
    cl::Kernel k(program, "mlt_pool_splat");
    KernelArgs(k)
        .value(q)
        .value<float>(weight)
        .value<cl_uint>(first ? 1u : 0u)
        .buffer<float>(buf.importance)
        .buffer<uint32_t>(buf.pixel_cdf)
        .buffer<float>(buf.targets)
        .buffer<uint32_t>(buf.pool_pixels)
        .buffer<float>(buf.pool_c)
        .buffer<cl_long>(buf.film_a)
        .buffer<cl_long>(buf.film_b)
        .buffer<cl_long>(buf.film_s)
        .buffer<cl_long>(buf.moments)
        .buffer<uint32_t>(buf.stats)
        .done();
    if (mine > 0) run_kernel_1d(device, k, mine);
}

// The chains' deferred splats into the films (mlt_flush): sign 1 at the end of the run (`count`:
// with their clamped components) and before a snapshot reads the films, -1 after it.
void ChainRun::flush(float sign, bool count) {
    size_t mine = 0;
    const MltParams q = with_share(chains, mine);
    cl::Kernel k(program, "mlt_flush");
    KernelArgs(k)
        .value(q)
        .value<float>(sign)
        .value<cl_uint>(count ? 1u : 0u)
        .buffer<float>(buf.importance)
        .buffer<uint32_t>(buf.pixel_cdf)
        .buffer<ChainState>(buf.states)
        .buffer<cl_long>(buf.film_a)
        .buffer<cl_long>(buf.film_b)
        .buffer<cl_long>(buf.film_s)
        .buffer<cl_long>(buf.moments)
        .buffer<uint32_t>(buf.stats)
        .buffer<uint32_t>(buf.visits)
        .done();
    if (mine > 0) run_kernel_1d(device, k, mine);
}

// I of every pool sample on the device, then b_k and the start states.
void ChainRun::bootstrap() {
    auto t0 = Clock::now();
    run_start(0, (size_t)K * boot);
    std::vector<float> pool((size_t)K * boot);
    device.queue().enqueueReadBuffer(buf.targets, CL_TRUE, 0, pool.size() * sizeof(float),
                                     pool.data());
    // Every rank gets the whole pool, so all choose the same start states.
    world::gather_shares(pool.data(), pool.size(), sizeof(float));
    // The samples' pixels only where the large steps are drawn by a map: to build it from the
    // pool, or for Var(I / q).
    const bool pool_map =
        o.target == MLT_TARGET_DIFFERENCE && o.large_step_pixels != LargeStepPixels::Uniform;
    std::vector<uint32_t> pool_pixels;
    if (pool_map || !pixel_cdf.empty()) {
        pool_pixels.resize(pool.size());
        device.queue().enqueueReadBuffer(buf.pool_pixels, CL_TRUE, 0,
                                         pool.size() * sizeof(uint32_t), pool_pixels.data());
        world::gather_shares(pool_pixels.data(), pool.size(), sizeof(uint32_t));
    }
    if (pool_map) pool_pixel_map(pool, pool_pixels);
    cap_timed_run(seconds_since(t0));
    std::vector<uint32_t> start_index = choose_starts(pool, pool_pixels);
    device.queue().enqueueWriteBuffer(buf.start, CL_TRUE, 0, chains * sizeof(uint32_t),
                                      start_index.data());
    res.pool_splatted = p.lambda_boot > 0.0f;
    if (res.pool_splatted) pool_splat(1.0f, true);
    run_start(1, chains);
    res.seconds_bootstrap = seconds_since(t0);
}

// The chains, in launches of about 2^20 mutations for the progress line.
void ChainRun::run() {
    auto t0 = Clock::now();
    size_t mine = 0;
    MltParams q = with_share(chains, mine);
    // Eight single-scene chains per work-item where the scene's paths run in lanes
    // (MltOptions::lanes); the chains are the same either way. A two-scene upload has no lane
    // kernel (lane_support), so only the luminance target of one scene gets here.
    const bool lanes = o.target == MLT_TARGET_LUMINANCE &&
                       lanes_chosen(o.lanes, device.entry().is_cpu, scene.lane_kernel);
    res.kernel = lanes ? chain_lane_kernel(scene.lane_kernel) : "mlt_step";
    const size_t work_items = lanes ? (mine + MLT_LANES - 1) / MLT_LANES : mine;
    cl::Kernel ks(program, res.kernel.c_str());
    KernelArgs step_args(ks);
    step_args.scene(scene);
    const size_t params_arg = step_args.index_of_next();
    step_args.value(q)
        .buffer<float>(buf.importance)
        .buffer<uint32_t>(buf.pixel_cdf)
        .buffer<float>(buf.u_cur)
        .buffer<float>(buf.u_prop)
        .buffer<ChainState>(buf.states)
        .buffer<cl_long>(buf.film_a)
        .buffer<cl_long>(buf.film_b)
        .buffer<cl_long>(buf.film_s)
        .buffer<uint32_t>(buf.stats)
        .buffer<uint32_t>(buf.visits)
        .buffer<cl_long>(buf.moments)
        .done();
    // A two-scene state traces a path in each scene (mlt_evaluate): two traces per mutation.
    uint32_t per_launch = work_per_invocation(
        device.entry(), std::max<uint32_t>(1, (1u << 20) / (uint32_t)chains), scene.info.max_depth,
        scene.info.num_scenes);
    Progress progress("mlt", o.quiet);
    LaunchPacer pacer(o.control, per_launch);
    const bool timed = o.control && o.control->timed();
    // Burn-in first (splat = 0): the chains move from their bootstrap starts, nothing is splatted.
    const uint32_t all = o.burnin + mpc;
    for (uint32_t done = 0; done < all;) {
        p.splat = done >= o.burnin ? 1u : 0u;
        auto t_launch = Clock::now();
        // The burn-in is not cut short by a deadline: its mutations are not the estimate.
        p.mutations = p.splat ? (uint32_t)pacer.next(all - done)
                              : std::min(per_launch, o.burnin - done);
        if (p.mutations == 0) break;
        q.splat = p.splat;
        q.mutations = p.mutations;
        step_args.reset(params_arg, q);
        if (mine > 0) run_kernel_1d(device, ks, work_items);
        done += p.mutations;
        if (p.splat) {
            pacer.launched(p.mutations, seconds_since(t_launch));
            splatted = done - o.burnin;
        }
        progress.update(timed ? 1.0 - o.control->seconds_left() /
                                      std::max(1e-9, seconds_since(t0) + o.control->seconds_left())
                              : (double)done / all,
                        timed ? fmt::format("{} mutations per chain", done)
                              : fmt::format("{}/{} mutations per chain", done, all));
        if (o.on_snapshot && o.control && splatted > 0 && done < all &&
            o.control->snapshot_due()) {
            o.on_snapshot(resolve(splatted, false));
            o.control->snapshot_written();
        }
    }
    if (splatted > 0) flush(1.0f, true);
    progress.done();
    res.seconds_chains = seconds_since(t0);
}

// b-hat_k = |R| mean(I) from batch k's own bootstrap pool and, with b_from_large_steps, its own
// large-step proposals (ALGORITHM.md §3.1, rule 3), each an unbiased estimate of mean(I). They
// are combined by inverse variance: the pool's is stratified (var_stratified per sample), a large
// step's is not (var_iid). The weights come from the pooled bootstrap of all batches, fixed as b'
// is, so b-hat_k stays linear in batch k's own samples. The large-step sums come per chain, in
// chain order: deterministic.
void ChainRun::estimate_b(const std::vector<uint32_t>& counts, MltResult& r) {
    const double R = scene.info.num_scenes;
    std::vector<ChainState> st(chains);
    device.queue().enqueueReadBuffer(buf.states, CL_TRUE, 0, st.size() * sizeof(ChainState),
                                     st.data());
    world::gather_shares(st.data(), st.size(), sizeof(ChainState));
    r.b.resize(K);
    r.b_relvar.resize(K);
    for (int k = 0; k < K; ++k) {
        double large = 0, n_large = 0;
        if (o.b_from_large_steps)
            for (uint32_t c = (uint32_t)k * cpb; c < (uint32_t)(k + 1) * cpb; ++c) {
                large += (double)st[c].large_sum - (double)st[c].large_comp;
                n_large += counts[(size_t)c * MLT_STAT_COUNT + MLT_STAT_LARGE_PROPOSED];
            }
        // Precisions (inverse variances of the two means); a zero variance takes all the weight.
        double prec_pool = var_stratified > 0 ? boot / var_stratified : HUGE_VAL;
        double prec_large = n_large > 0 && var_large > 0 ? n_large / var_large : 0;
        double w_large = std::isinf(prec_pool) ? 0 : prec_large / (prec_pool + prec_large);
        double mean = (1 - w_large) * pool_sum[k] / boot;
        if (w_large > 0) mean += w_large * large / n_large;
        r.b[k] = R * mean;
        double var = std::isinf(prec_pool) ? 0 : 1 / (prec_pool + prec_large);
        r.b_relvar[k] = pool_mean > 0 ? var / (pool_mean * pool_mean) : 0;
    }
}

// X_k = (b' / spp_k) (A + (b-hat_k / b' - 1) S) / scale (ALGORITHM.md §3.1, rule 3): A the
// splats, S their sensitivity to b'. Without large-step weights S = A, so X_k = b-hat_k / spp_k A,
// §3's plain resolve. A batch with b' = 0 contributes 0 (§3).
void ChainRun::resolve_films(const std::vector<uint32_t>& counts, MltResult& r) {
    estimate_b(counts, r);
    // One batch at a time, through buffers reused from batch to batch: reading all K films at
    // once took K * 24 bytes per pixel and film (1.6 GB per step at 1920x1080 with the pair's
    // films), and faulting in that much fresh memory cost more than the copy itself.
    const size_t batch_len = (size_t)pixels * 3;
    auto read = [&](const cl::Buffer& b, size_t offset, size_t n, std::vector<cl_long>& v) {
        v.resize(n);
        device.queue().enqueueReadBuffer(b, CL_TRUE, offset * sizeof(cl_long),
                                         n * sizeof(cl_long), v.data());
        world::sum(v); // exact: the films are integers (mod 2^64), the ranks' chains disjoint
    };
    const bool has_s = p.lambda_b > 0.0f;
    const size_t stride = pair ? 6 : 3; // film S: per pixel, A's 3 then B's 3 for the pair
    std::vector<cl_long> fa, fb, fs;
    r.film_a.assign(K, std::vector<float>(batch_len));
    if (pair) r.film_b.assign(K, std::vector<float>(batch_len));
    const double bw = r.b_weights;
    for (int k = 0; k < K; ++k) {
        read(buf.film_a, (size_t)k * batch_len, batch_len, fa);
        if (pair) read(buf.film_b, (size_t)k * batch_len, batch_len, fb);
        if (has_s) read(buf.film_s, (size_t)k * pixels * stride, (size_t)pixels * stride, fs);
        const double scale = (has_s ? bw : r.b[k]) / r.spp_per_batch / p.fixed_scale;
        const double corr = has_s && bw > 0 ? r.b[k] / bw - 1.0 : 0.0;
        for (uint32_t j = 0; j < pixels; ++j)
            for (int c = 0; c < 3; ++c) {
                const size_t i = (size_t)j * 3 + c;
                double a = (double)fa[i], b = pair ? (double)fb[i] : 0.0;
                if (has_s) {
                    const size_t si = (size_t)j * stride + c;
                    a += corr * (double)fs[si];
                    if (pair) b += corr * (double)fs[si + 3];
                }
                r.film_a[k][i] = (float)(a * scale);
                if (pair) r.film_b[k][i] = (float)(b * scale);
            }
    }
}

// n = sum w as it is; the second moments scaled by c_k^2, c_k = b_k / spp_k (MltResult::moments).
// One batch at a time, as resolve_films.
void ChainRun::resolve_moments(MltResult& r) {
    const size_t per_batch = (size_t)pixels * MLT_MOMENTS_PER_PIXEL;
    std::vector<cl_long> m(per_batch);
    r.moments.assign(K, std::vector<double>(per_batch));
    for (int k = 0; k < K; ++k) {
        device.queue().enqueueReadBuffer(buf.moments, CL_TRUE, (size_t)k * per_batch * sizeof(cl_long),
                                         per_batch * sizeof(cl_long), m.data());
        world::sum(m);
        const double c = r.b[k] / r.spp_per_batch;
        for (size_t i = 0; i < per_batch; ++i) {
            const double v = m[i] / p.moment_scale;
            r.moments[k][i] = i % MLT_MOMENTS_PER_PIXEL == 0 ? v : v * c * c;
        }
    }
}

MltResult ChainRun::resolve(uint32_t splat_mutations, bool last) {
    MltResult r = res;
    // A snapshot: the chains' pending splats into the films while they are read (run() adds them
    // for good at the end).
    if (!last) flush(1.0f, false);
    // The pool went into the films with weight 1, right for lambda_mpc() mutations per chain
    // (lambda_boot); after m of them its weight is m / lambda_mpc() (a snapshot, a deadline, a
    // timed run's estimate). The correction is splatted, read with the films, and for a snapshot
    // taken out again: rint(-x) = -rint(x), so the films return to the same bits.
    const float correction =
        p.lambda_boot > 0.0f ? (float)((double)splat_mutations / lambda_mpc() - 1.0) : 0.0f;
    if (correction != 0.0f) pool_splat(correction, false);
    r.spp_per_batch = (double)cpb * splat_mutations / pixels;
    r.mutations = (uint64_t)chains * splat_mutations;
    // The per-chain counters, once: b-hat_k needs each batch's large-step count.
    std::vector<uint32_t> counts((size_t)chains * MLT_STAT_COUNT);
    device.queue().enqueueReadBuffer(buf.stats, CL_TRUE, 0, counts.size() * sizeof(uint32_t),
                                     counts.data());
    world::sum(counts); // a chain's counters are zero on every rank but its own
    for (size_t i = 0; i < counts.size(); ++i)
        r.stats.counts[i % MLT_STAT_COUNT] += counts[i];
    resolve_films(counts, r);
    r.visits.resize(pixels);
    device.queue().enqueueReadBuffer(buf.visits, CL_TRUE, 0, pixels * sizeof(uint32_t),
                                     r.visits.data());
    world::sum(r.visits);
    if (o.per_sample) resolve_moments(r);
    if (correction != 0.0f && !last) pool_splat(-correction, false);
    if (!last) flush(-1.0f, false);
    return r;
}

} // namespace

MltResult run_mlt(Device& device, const cl::Program& program, const DeviceScene& scene,
                  const MltOptions& options) {
    ChainRun run(device, program, scene, options);
    run.plan();
    run.allocate();
    run.bootstrap();
    run.run();
    return run.resolve(run.splatted, true);
}

void record_chain_metadata(const MltResult& r, bool two_scenes, const std::string& prefix,
                           std::map<std::string, std::string>& metadata) {
    const std::string key = "mltedit:" + prefix;
    metadata[key + "acceptance_large"] =
        fmt::format("{:.4f}", r.stats.acceptance(MLT_STAT_LARGE_PROPOSED));
    metadata[key + "acceptance_small"] =
        fmt::format("{:.4f}", r.stats.acceptance(MLT_STAT_SMALL_PROPOSED));
    if (two_scenes)
        metadata[key + "acceptance_flip"] =
            fmt::format("{:.4f}", r.stats.acceptance(MLT_STAT_FLIP_PROPOSED));
    metadata[key + "clamped_splats"] = std::to_string(r.stats.counts[MLT_STAT_CLAMPED]);
    metadata[key + "bootstrap"] = std::to_string(r.bootstrap);
    metadata[key + "pool_ess"] = fmt::format("{:.4g}", r.pool_ess);
    metadata[key + "p_large"] = fmt::format("{:.4g}", r.p_large);
    metadata[key + "chains"] = std::to_string(r.chains);
    metadata[key + "large_step_pixels"] = r.large_by_importance ? "importance" : "uniform";
    metadata[key + "pool_splats"] = r.pool_splatted ? "on" : "off";
    std::string bs;
    for (double b : r.b)
        bs += fmt::format("{}{:.6g}", bs.empty() ? "" : " ", b);
    metadata[key + "b"] = bs;
    metadata[key + "b_weights"] = fmt::format("{:.6g}", r.b_weights);
    metadata[key + "b_relative_error"] = fmt::format("{:.3g}", r.b_relative_error());
}

namespace {

// Film A of a chain run as an image: the batch mean and its batch-means variance.
RenderedImage image_of(const MltResult& r, const MltOptions& o) {
    RenderedImage img;
    img.width = r.width;
    img.height = r.height;
    // Under a time budget or in a snapshot, the mutations per pixel it reached.
    img.spp = (o.control && o.control->timed()) || (double)r.mutations < o.spp * r.width * r.height
                  ? (int)std::lround((double)r.mutations / ((double)r.width * r.height))
                  : (int)std::lround(o.spp);
    batch_mean_and_variance(r.film_a, img.mean, img.variance);
    img.seconds = r.seconds_bootstrap + r.seconds_chains;
    img.paths = r.mutations;
    img.nonfinite_samples = r.stats.counts[MLT_STAT_NONFINITE];
    img.kernel = r.kernel;
    return img;
}

} // namespace

RenderedImage render_mlt_image(Device& device, const cl::Program& program, const DeviceScene& scene,
                               const MltOptions& options,
                               std::map<std::string, std::string>& metadata,
                               const std::function<void(const RenderedImage&)>& on_snapshot) {
    if (options.target == MLT_TARGET_PAIR)
        throw std::logic_error("render_mlt_image resolves film A only; the pair target has two");
    MltOptions o = options;
    if (on_snapshot)
        o.on_snapshot = [&](const MltResult& part) { on_snapshot(image_of(part, o)); };
    MltResult r = run_mlt(device, program, scene, o);
    RenderedImage img = image_of(r, o);
    metadata["mltedit:chains"] = std::to_string(r.chains);
    metadata["mltedit:batches"] = std::to_string(r.batches);
    metadata["mltedit:mutations_per_pixel_per_batch"] = fmt::format("{:.4g}", r.spp_per_batch);
    record_chain_metadata(r, scene.info.num_scenes == 2, "", metadata);
    if (r.stats.counts[MLT_STAT_CLAMPED] > 0)
        fmt::print(stderr, "warning: {} splat components exceeded the bound and were clamped\n",
                   r.stats.counts[MLT_STAT_CLAMPED]);
    return img;
}

} // namespace mltedit
