#include "host/rerender/rjn16.h"

#include "host/cl/device_memory.h"
#include "host/cl/kernel_program.h"
#include "host/render/path_tracer.h"
#include "host/util/world.h"

#include <fmt/format.h>

#include <algorithm>

namespace mltedit {
namespace {

// The kernel's five float4 accumulators per pixel, in kernels/rjn16.cl's order: mean(d), mean(f),
// M2(d), M2(f) and the co-moment of (d, f), with d = c^f_T - c^h_S and f = c^f_T.
constexpr int kAccumulators = 5;

std::vector<float> rgb_of(const std::vector<float>& rgba, size_t pixels) {
    std::vector<float> v(pixels * 3);
    for (size_t p = 0; p < pixels; ++p)
        for (int c = 0; c < 3; ++c)
            v[p * 3 + c] = rgba[p * 4 + c];
    return v;
}

std::vector<double> to_double(const std::vector<float>& v) {
    return std::vector<double>(v.begin(), v.end());
}

// The means and, from the co-moments, their per-sample moments: the samples are independent,
// so the per-sample formula is exact here (ALGORITHM.md §5; host/render/estimators.h).
void resolve(const std::vector<std::vector<float>>& acc, size_t pixels, int spp,
             Rjn16Samples& out) {
    out.mean_d = rgb_of(acc[0], pixels);
    out.mean_f = rgb_of(acc[1], pixels);
    PerSampleSums centred; // Welford's co-moments: sum_d, sum_f stay empty
    centred.count.assign(pixels, (double)spp);
    centred.sum_dd = to_double(rgb_of(acc[2], pixels));
    centred.sum_ff = to_double(rgb_of(acc[3], pixels));
    centred.sum_df = to_double(rgb_of(acc[4], pixels));
    out.moments = step2_moments_per_sample(centred);
}

} // namespace

Rjn16Samples render_rjn16_samples(Device& device, const cl::Program& program,
                                  const DeviceScene& scene, int spp, uint32_t seed,
                                  bool russian_roulette, bool quiet, SamplingControl* control,
                                  const std::function<void(const Rjn16Samples&)>& snapshot) {
    if (scene.info.num_scenes != 2u)
        throw std::logic_error("render_rjn16_samples needs a two-scene upload");
    if (spp <= 0) throw std::invalid_argument("RJN16 needs at least one sample per pixel");
    const size_t pixels = (size_t)scene.info.width * scene.info.height;
    const size_t bytes = pixels * 4 * sizeof(float);
    check_device_memory(
        device, fmt::format("RJN16 on a {}x{} image", scene.info.width, scene.info.height),
        std::vector<BufferNeed>(kAccumulators, BufferNeed{"an accumulator film", bytes}));
    std::vector<cl::Buffer> acc;
    for (int i = 0; i < kAccumulators; ++i) {
        acc.emplace_back(device.context(), CL_MEM_READ_WRITE, bytes);
        device.queue().enqueueFillBuffer(acc.back(), 0.0f, 0, bytes);
    }
    cl::Kernel k(program, "render_rjn16");
    KernelArgs args(k);
    args.scene(scene);
    const size_t pass_arg = args.index_of_next();
    args.value(PtPass{});
    for (int i = 0; i < kAccumulators; ++i)
        args.buffer<cl_float4>(acc[i]);
    args.done();
    // Half the paths of a path-tracing pass per launch: every sample is two traces.
    int per_pass = (int)work_per_invocation(
        device.entry(), (unsigned)std::clamp<size_t>((1u << 19) / std::max<size_t>(pixels, 1), 1, 64),
        scene.info.max_depth, 2);
    // The accumulators after `done` samples per pixel: read back and resolved.
    auto samples_after = [&](int done) {
        Rjn16Samples s;
        s.spp = done;
        s.traces = 2ull * pixels * (uint64_t)done;
        std::vector<std::vector<float>> host(kAccumulators, std::vector<float>(pixels * 4));
        for (int i = 0; i < kAccumulators; ++i) {
            device.queue().enqueueReadBuffer(acc[i], CL_TRUE, 0, bytes, host[i].data());
            world::gather_shares(host[i].data(), pixels, 4 * sizeof(float)); // ranks' pixels
        }
        resolve(host, pixels, done, s);
        return s;
    };
    auto on_snapshot = [&](int done) {
        Rjn16Samples s = samples_after(done);
        s.seconds = 0;
        snapshot(s);
    };
    PassesRun run = run_passes(device, k, args, pass_arg, pixels, spp, per_pass, seed,
                               russian_roulette, "rjn16", quiet, control,
                               snapshot ? std::function<void(int)>(on_snapshot) : nullptr);
    Rjn16Samples out = samples_after(run.spp);
    out.seconds = run.seconds;
    return out;
}

} // namespace mltedit
