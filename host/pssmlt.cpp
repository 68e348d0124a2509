#include "host/pssmlt.h"

#include "host/estimators.h"
#include "host/kernel_program.h"
#include "host/path_tracer.h"
#include "host/progress.h"
#include "kernels/shared/rng.h"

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

MltResult run_mlt(Device& device, const cl::Program& program, const DeviceScene& scene,
                  const MltOptions& o) {
    if (o.batches < 1) throw std::invalid_argument("--batches must be at least 1");
    if (!(o.spp > 0)) throw std::invalid_argument("--spp must be positive");
    if (o.p_large < 0 || o.p_large > 1 || o.p_flip < 0 || o.p_flip > 1)
        throw std::invalid_argument("--plarge and --pflip must lie in [0, 1]");
    const SceneInfo& info = scene.info;
    const uint32_t pixels = info.width * info.height;
    const uint32_t dims = MLT_NUM_DIMS(info.max_depth);
    const int K = o.batches;
    double total = o.spp * pixels;
    int chains = o.chains > 0 ? o.chains : default_chain_count(total, K);
    if (chains % K != 0)
        throw std::invalid_argument(
            fmt::format("--chains {} is not a multiple of --batches {}", chains, K));
    const uint32_t cpb = (uint32_t)(chains / K);
    const uint32_t mpc = (uint32_t)std::ceil(total / chains); // mutations per chain
    if ((double)mpc * (2.0 * dims + 4) >= 4294967296.0)
        throw std::invalid_argument(fmt::format(
            "{} mutations per chain exceed one chain's random stream: use more --chains", mpc));
    const uint32_t boot = (uint32_t)std::max(1, o.bootstrap / K);
    if (!o.importance.empty() && o.importance.size() != pixels)
        throw std::invalid_argument("importance image has the wrong size");

    MltParams p{};
    p.seed = o.seed;
    p.target = o.target;
    p.dims = dims;
    p.chains = (uint32_t)chains;
    p.chains_per_batch = cpb;
    p.bootstrap_per_batch = boot;
    p.pixels = pixels;
    p.p_large = o.p_large;
    p.p_flip = o.p_flip;
    p.s1 = 1.0f / 1024.0f;
    p.s2 = 1.0f / 64.0f;
    // Splat components are bounded by 2 / 0.0722 < 32 (mlt_chain.h). With at most 2 splats per
    // mutation, |film| <= 2 * cpb * mpc * 32 * scale, kept below 2^62.
    p.splat_bound = 32.0f;
    double max_scale = std::ldexp(1.0, 62) / (2.0 * cpb * (double)mpc * p.splat_bound);
    p.fixed_scale = (float)std::ldexp(1.0, std::min(40, (int)std::floor(std::log2(max_scale))));
    // Moments are bounded by splat_bound^2 per splat (mlt_splat_moments).
    double max_moment_scale = max_scale / p.splat_bound;
    p.per_sample = o.per_sample ? 1u : 0u;
    p.moment_scale =
        (float)std::ldexp(1.0, std::min(40, (int)std::floor(std::log2(max_moment_scale))));

    MltResult res;
    res.width = (int)info.width;
    res.height = (int)info.height;
    res.batches = K;
    res.chains = chains;
    res.spp_per_batch = (double)cpb * mpc / pixels;
    res.mutations = (uint64_t)chains * mpc;
    const bool pair = o.target == MLT_TARGET_PAIR;

    size_t bytes = 0, state_bytes = 0;
    cl::Buffer importance = device_buffer<float>(device, pixels, bytes);
    std::vector<float> imp = o.importance.empty() ? std::vector<float>(pixels, 1.0f) : o.importance;
    device.queue().enqueueWriteBuffer(importance, CL_TRUE, 0, pixels * sizeof(float), imp.data());
    cl::Buffer targets = device_buffer<float>(device, (size_t)K * boot, bytes);
    cl::Buffer start = device_buffer<uint32_t>(device, chains, state_bytes);
    cl::Buffer u_cur = device_buffer<float>(device, (size_t)chains * dims, state_bytes);
    cl::Buffer u_prop = device_buffer<float>(device, (size_t)chains * dims, state_bytes);
    cl::Buffer states = device_buffer<ChainState>(device, chains, state_bytes);
    cl::Buffer stats =
        device_buffer<uint32_t>(device, (size_t)chains * MLT_STAT_COUNT, state_bytes);
    size_t film_len = (size_t)K * pixels * 3;
    cl::Buffer film_a = device_buffer<cl_long>(device, film_len, bytes);
    cl::Buffer film_b = device_buffer<cl_long>(device, pair ? film_len : 1, bytes);
    cl::Buffer visits = device_buffer<uint32_t>(device, pixels, bytes);
    const size_t moments_len = o.per_sample ? (size_t)K * pixels * MLT_MOMENTS_PER_PIXEL : 1;
    cl::Buffer moments = device_buffer<cl_long>(device, moments_len, bytes);
    res.state_bytes = state_bytes;

    // 1. Bootstrap: I of every pool sample, then b_k and the start states on the host.
    auto t0 = Clock::now();
    cl::Kernel kb(program, "mlt_bootstrap");
    KernelArgs(kb).scene(scene).value(p).buffer<float>(importance).buffer<float>(targets).done();
    run_kernel_1d(device, kb, (size_t)K * boot);
    std::vector<float> pool((size_t)K * boot);
    device.queue().enqueueReadBuffer(targets, CL_TRUE, 0, pool.size() * sizeof(float), pool.data());
    const double R = info.num_scenes; // |R|: forget it and the image is half-scale
    std::vector<uint32_t> start_index(chains);
    res.b.resize(K);
    res.bootstrap_var.resize(K);
    for (int k = 0; k < K; ++k) {
        std::vector<double> cdf(boot);
        double sum = 0, sum2 = 0;
        for (uint32_t i = 0; i < boot; ++i) {
            double v = pool[(size_t)k * boot + i];
            sum += v;
            sum2 += v * v;
            cdf[i] = sum;
        }
        res.b[k] = R * (sum / boot);
        res.bootstrap_var[k] = bootstrap_relative_variance(sum, sum2, boot);
        for (uint32_t c = 0; c < cpb; ++c) {
            double u = hash_uniform(rng_key(MLT_RNG_START, o.seed, (uint)k, c), 0u) * sum;
            size_t i = std::upper_bound(cdf.begin(), cdf.end(), u) - cdf.begin();
            start_index[(size_t)k * cpb + c] = (uint32_t)std::min<size_t>(i, boot - 1);
        }
    }
    device.queue().enqueueWriteBuffer(start, CL_TRUE, 0, chains * sizeof(uint32_t),
                                      start_index.data());
    cl::Kernel ki(program, "mlt_init");
    KernelArgs(ki)
        .scene(scene)
        .value(p)
        .buffer<float>(importance)
        .buffer<uint32_t>(start)
        .buffer<float>(u_cur)
        .buffer<ChainState>(states)
        .done();
    run_kernel_1d(device, ki, chains);
    res.seconds_bootstrap = seconds_since(t0);

    // 2. The chains, in launches of about 2^20 mutations for the progress line.
    t0 = Clock::now();
    cl::Kernel ks(program, "mlt_step");
    KernelArgs step_args(ks);
    step_args.scene(scene);
    const size_t params_arg = step_args.index_of_next();
    step_args.value(p)
        .buffer<float>(importance)
        .buffer<float>(u_cur)
        .buffer<float>(u_prop)
        .buffer<ChainState>(states)
        .buffer<cl_long>(film_a)
        .buffer<cl_long>(film_b)
        .buffer<uint32_t>(stats)
        .buffer<uint32_t>(visits)
        .buffer<cl_long>(moments)
        .done();
    uint32_t per_launch = std::max<uint32_t>(1, (1u << 20) / (uint32_t)chains);
    Progress progress("mlt", o.quiet);
    for (uint32_t done = 0; done < mpc;) {
        p.mutations = std::min(per_launch, mpc - done);
        step_args.reset(params_arg, p);
        run_kernel_1d(device, ks, chains);
        done += p.mutations;
        progress.update((double)done / mpc, fmt::format("{}/{} mutations per chain", done, mpc));
    }
    progress.done();
    res.seconds_chains = seconds_since(t0);

    // 3. Resolve: X_k = b_k / spp_k * (sum of splats) / scale.
    std::vector<cl_long> fa(film_len), fb(pair ? film_len : 0);
    device.queue().enqueueReadBuffer(film_a, CL_TRUE, 0, film_len * sizeof(cl_long), fa.data());
    if (pair)
        device.queue().enqueueReadBuffer(film_b, CL_TRUE, 0, film_len * sizeof(cl_long), fb.data());
    res.film_a.assign(K, std::vector<float>(pixels * 3));
    if (pair) res.film_b.assign(K, std::vector<float>(pixels * 3));
    for (int k = 0; k < K; ++k) {
        double f = res.b[k] / res.spp_per_batch / p.fixed_scale;
        for (size_t i = 0; i < (size_t)pixels * 3; ++i) {
            res.film_a[k][i] = (float)(fa[(size_t)k * pixels * 3 + i] * f);
            if (pair) res.film_b[k][i] = (float)(fb[(size_t)k * pixels * 3 + i] * f);
        }
    }
    res.visits.resize(pixels);
    device.queue().enqueueReadBuffer(visits, CL_TRUE, 0, pixels * sizeof(uint32_t),
                                     res.visits.data());
    if (o.per_sample) {
        std::vector<cl_long> m(moments_len);
        device.queue().enqueueReadBuffer(moments, CL_TRUE, 0, moments_len * sizeof(cl_long),
                                         m.data());
        res.moments.assign(K, std::vector<double>((size_t)pixels * MLT_MOMENTS_PER_PIXEL));
        for (int k = 0; k < K; ++k) {
            double c = res.b[k] / res.spp_per_batch;
            for (size_t i = 0; i < (size_t)pixels * MLT_MOMENTS_PER_PIXEL; ++i) {
                double v = m[(size_t)k * pixels * MLT_MOMENTS_PER_PIXEL + i] / p.moment_scale;
                res.moments[k][i] = i % MLT_MOMENTS_PER_PIXEL == 0 ? v : v * c * c;
            }
        }
    }
    std::vector<uint32_t> st((size_t)chains * MLT_STAT_COUNT);
    device.queue().enqueueReadBuffer(stats, CL_TRUE, 0, st.size() * sizeof(uint32_t), st.data());
    for (size_t i = 0; i < st.size(); ++i)
        res.stats.counts[i % MLT_STAT_COUNT] += st[i];
    return res;
}

RenderedImage render_mlt_image(Device& device, const cl::Program& program, const DeviceScene& scene,
                               const MltOptions& options,
                               std::map<std::string, std::string>& metadata) {
    if (options.target == MLT_TARGET_PAIR)
        throw std::logic_error("render_mlt_image resolves film A only; the pair target has two");
    MltResult r = run_mlt(device, program, scene, options);
    const MltOptions& o = options;
    RenderedImage img;
    img.width = r.width;
    img.height = r.height;
    img.spp = (int)std::lround(o.spp);
    batch_mean_and_variance(r.film_a, img.mean, img.variance);
    img.seconds = r.seconds_bootstrap + r.seconds_chains;
    img.paths = r.mutations;
    img.nonfinite_samples = r.stats.counts[MLT_STAT_NONFINITE];
    metadata["mltedit:chains"] = std::to_string(r.chains);
    metadata["mltedit:batches"] = std::to_string(r.batches);
    metadata["mltedit:mutations_per_pixel_per_batch"] = fmt::format("{:.4g}", r.spp_per_batch);
    metadata["mltedit:acceptance_large"] =
        fmt::format("{:.4f}", r.stats.acceptance(MLT_STAT_LARGE_PROPOSED));
    metadata["mltedit:acceptance_small"] =
        fmt::format("{:.4f}", r.stats.acceptance(MLT_STAT_SMALL_PROPOSED));
    if (scene.info.num_scenes == 2)
        metadata["mltedit:acceptance_flip"] =
            fmt::format("{:.4f}", r.stats.acceptance(MLT_STAT_FLIP_PROPOSED));
    metadata["mltedit:clamped_splats"] = std::to_string(r.stats.counts[MLT_STAT_CLAMPED]);
    std::string bs;
    for (double b : r.b)
        bs += fmt::format("{}{:.6g}", bs.empty() ? "" : " ", b);
    metadata["mltedit:b"] = bs;
    if (r.stats.counts[MLT_STAT_CLAMPED] > 0)
        fmt::print(stderr, "warning: {} splat components exceeded the bound and were clamped\n",
                   r.stats.counts[MLT_STAT_CLAMPED]);
    return img;
}

} // namespace mltedit
