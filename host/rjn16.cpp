#include "host/rjn16.h"

#include "host/kernel_program.h"
#include "host/progress.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

namespace mltedit {

Rjn16Samples render_rjn16_samples(Device& device, const cl::Program& program,
                                  const DeviceScene& scene, int spp, uint32_t seed, bool quiet) {
    if (scene.info.num_scenes != 2u)
        throw std::logic_error("render_rjn16_samples needs a two-scene upload");
    if (spp <= 0) throw std::invalid_argument("RJN16 needs at least one sample per pixel");
    const size_t pixels = (size_t)scene.info.width * scene.info.height;
    const size_t bytes = pixels * 4 * sizeof(float);
    std::vector<cl::Buffer> acc;
    for (int i = 0; i < 5; ++i) {
        acc.emplace_back(device.context(), CL_MEM_READ_WRITE, bytes);
        device.queue().enqueueFillBuffer(acc.back(), 0.0f, 0, bytes);
    }
    cl::Kernel k(program, "render_rjn16");
    KernelArgs args(k);
    args.scene(scene);
    const size_t pass_arg = args.index_of_next();
    args.value(PtPass{});
    for (int i = 0; i < 5; ++i)
        args.buffer<cl_float4>(acc[i]);
    args.done();
    // Half the paths of a path-tracing pass per launch: every sample is two traces.
    int per_pass = (int)std::clamp<size_t>((1u << 19) / std::max<size_t>(pixels, 1), 1, 64);
    Progress progress("rjn16", quiet);
    auto t0 = std::chrono::steady_clock::now();
    for (int begin = 0; begin < spp; begin += per_pass) {
        PtPass pass{};
        pass.seed = seed;
        pass.sample_begin = (uint)begin;
        pass.samples = (uint)std::min(per_pass, spp - begin);
        args.reset(pass_arg, pass);
        run_kernel_1d(device, k, pixels);
        int done = begin + (int)pass.samples;
        progress.update((double)done / spp, fmt::format("{}/{} spp", done, spp));
    }
    progress.done();
    Rjn16Samples out;
    out.spp = spp;
    out.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    out.traces = 2ull * pixels * (uint64_t)spp;
    std::vector<std::vector<float>> host(5, std::vector<float>(pixels * 4));
    for (int i = 0; i < 5; ++i)
        device.queue().enqueueReadBuffer(acc[i], CL_TRUE, 0, bytes, host[i].data());
    auto rgb = [&](int i) {
        std::vector<float> v(pixels * 3);
        for (size_t p = 0; p < pixels; ++p)
            for (int c = 0; c < 3; ++c)
                v[p * 3 + c] = host[i][p * 4 + c];
        return v;
    };
    out.mean_d = rgb(0);
    out.mean_f = rgb(1);
    // Per-sample statistics are valid here: the samples are independent (ALGORITHM.md §5).
    const double n = spp, denom = n > 1 ? (n - 1) * n : 0;
    std::vector<float> m2d = rgb(2), m2f = rgb(3), cdf = rgb(4);
    out.moments.var_d.resize(pixels * 3);
    out.moments.var_f.resize(pixels * 3);
    out.moments.cov_df.resize(pixels * 3);
    for (size_t i = 0; i < pixels * 3; ++i) {
        out.moments.var_d[i] = denom > 0 ? (float)(m2d[i] / denom) : 0.0f;
        out.moments.var_f[i] = denom > 0 ? (float)(m2f[i] / denom) : 0.0f;
        out.moments.cov_df[i] = denom > 0 ? (float)(cdf[i] / denom) : 0.0f;
    }
    return out;
}

} // namespace mltedit
