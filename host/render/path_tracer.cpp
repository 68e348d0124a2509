#include "host/render/path_tracer.h"

#include "host/render/estimators.h"
#include "host/cl/device_memory.h"
#include "host/cl/kernel_program.h"
#include "host/util/progress.h"
#include "host/util/world.h"

#include <fmt/format.h>

#include <algorithm>
#include <chrono>

namespace mltedit {

PassesRun run_passes(Device& device, cl::Kernel& kernel, KernelArgs& args, size_t pass_arg,
                     size_t pixels, int spp, int per_pass, uint32_t seed, bool russian_roulette,
                     const char* label, bool quiet, SamplingControl* control,
                     const std::function<void(int)>& snapshot) {
    Progress progress(label, quiet);
    auto t0 = std::chrono::steady_clock::now();
    LaunchPacer pacer(control, (uint64_t)per_pass, true);
    // This rank's pixels (all of them in one process); the caller gathers the films.
    const auto [first, last] = world::share(pixels);
    int done = 0;
    while (uint64_t units = pacer.next((uint64_t)(spp - done))) {
        auto t_pass = std::chrono::steady_clock::now();
        PtPass pass{};
        pass.seed = seed;
        pass.sample_begin = (uint)done;
        pass.samples = (uint)units;
        pass.rr = russian_roulette ? 1u : 0u;
        pass.first = (uint)first;
        pass.last = (uint)last;
        args.reset(pass_arg, pass);
        if (last > first) run_kernel_1d(device, kernel, last - first);
        done += (int)units;
        pacer.launched(units, std::chrono::duration<double>(std::chrono::steady_clock::now() -
                                                            t_pass)
                                  .count());
        double fraction = (double)done / spp;
        if (control && control->timed())
            fraction = std::max(fraction, 1.0 - control->seconds_left() /
                                                    std::max(1e-9, progress.elapsed() +
                                                                       control->seconds_left()));
        progress.update(fraction, control && control->timed()
                                      ? fmt::format("{} spp", done)
                                      : fmt::format("{}/{} spp", done, spp));
        // A snapshot needs two samples per pixel: the variance of one is unknown.
        if (snapshot && control && done >= 2 && done < spp && control->snapshot_due()) {
            snapshot(done);
            control->snapshot_written();
        }
    }
    PassesRun run;
    run.seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    run.spp = done;
    progress.done();
    return run;
}

namespace {

// render_pt's accumulators per pixel: running mean and Welford's M2 (float4), dropped samples
// and rays cast.
struct PtBuffers {
    cl::Buffer mean, m2, nonfinite, ray_count;
};

PtBuffers allocate_pt(Device& device, size_t pixels, const SceneInfo& info) {
    check_device_memory(device,
                        fmt::format("path tracing a {}x{} image", info.width, info.height),
                        {{"the mean film", pixels * 4 * sizeof(float)},
                         {"the second-moment film", pixels * 4 * sizeof(float)},
                         {"the per-pixel counters", 2 * pixels * sizeof(uint32_t)}});
    const cl::Context& ctx = device.context();
    PtBuffers b{cl::Buffer(ctx, CL_MEM_READ_WRITE, pixels * 4 * sizeof(float)),
                cl::Buffer(ctx, CL_MEM_READ_WRITE, pixels * 4 * sizeof(float)),
                cl::Buffer(ctx, CL_MEM_READ_WRITE, pixels * sizeof(uint32_t)),
                cl::Buffer(ctx, CL_MEM_READ_WRITE, pixels * sizeof(uint32_t))};
    device.queue().enqueueFillBuffer(b.ray_count, 0u, 0, pixels * sizeof(uint32_t));
    device.queue().enqueueFillBuffer(b.mean, 0.0f, 0, pixels * 4 * sizeof(float));
    device.queue().enqueueFillBuffer(b.m2, 0.0f, 0, pixels * 4 * sizeof(float));
    device.queue().enqueueFillBuffer(b.nonfinite, 0u, 0, pixels * sizeof(uint32_t));
    return b;
}

// The mean and the variance of the mean per pixel, with the dropped samples and rays summed.
void resolve_pt(Device& device, const PtBuffers& b, size_t pixels, int spp, RenderedImage& img) {
    std::vector<float> mean4(pixels * 4), m24(pixels * 4);
    std::vector<uint32_t> bad(pixels), rays(pixels);
    device.queue().enqueueReadBuffer(b.ray_count, CL_TRUE, 0, rays.size() * sizeof(uint32_t),
                                     rays.data());
    device.queue().enqueueReadBuffer(b.mean, CL_TRUE, 0, mean4.size() * sizeof(float),
                                     mean4.data());
    device.queue().enqueueReadBuffer(b.m2, CL_TRUE, 0, m24.size() * sizeof(float), m24.data());
    device.queue().enqueueReadBuffer(b.nonfinite, CL_TRUE, 0, bad.size() * sizeof(uint32_t),
                                     bad.data());
    // Each rank rendered its own pixels: the gather copies them, bit for bit.
    world::gather_shares(mean4.data(), pixels, 4 * sizeof(float));
    world::gather_shares(m24.data(), pixels, 4 * sizeof(float));
    world::gather_shares(bad.data(), pixels, sizeof(uint32_t));
    world::gather_shares(rays.data(), pixels, sizeof(uint32_t));
    img.mean.resize(pixels * 3);
    img.variance.resize(pixels * 3);
    const double n = spp;
    for (size_t i = 0; i < pixels; ++i) {
        for (int c = 0; c < 3; ++c) {
            img.mean[i * 3 + c] = mean4[i * 4 + c];
            // Welford's M2 of the samples: the variance of their mean (host/render/estimators.h).
            img.variance[i * 3 + c] = (float)mean_covariance(m24[i * 4 + c], n);
        }
        img.nonfinite_samples += bad[i];
        img.rays += rays[i];
    }
}

} // namespace

RenderedImage render_path_traced(Device& device, const cl::Program& program,
                                 const DeviceScene& scene, const PathTraceOptions& options) {
    if (scene.info.num_scenes != 1u)
        throw std::logic_error("render_path_traced renders one scene; got a two-scene upload");
    if (options.spp <= 0) throw std::invalid_argument("--spp must be positive");
    const size_t pixels = (size_t)scene.info.width * scene.info.height;
    RenderedImage img;
    img.width = (int)scene.info.width;
    img.height = (int)scene.info.height;
    img.spp = options.spp;

    PtBuffers b = allocate_pt(device, pixels, scene.info);
    const bool lanes = lanes_chosen(options.lanes, device.entry().is_cpu, scene.lane_kernel);
    img.kernel = lanes ? scene.lane_kernel : "render_pt";
    cl::Kernel k(program, img.kernel.c_str());
    KernelArgs args(k);
    args.scene(scene);
    const size_t pass_arg = args.index_of_next();
    args.value(PtPass{})
        .buffer<cl_float4>(b.mean)
        .buffer<cl_float4>(b.m2)
        .buffer<uint32_t>(b.nonfinite)
        .buffer<uint32_t>(b.ray_count)
        .done();
    int per_pass = options.samples_per_pass > 0
                       ? options.samples_per_pass
                       : (int)work_per_invocation(
                             device.entry(),
                             (unsigned)std::clamp<size_t>((1u << 20) / std::max<size_t>(pixels, 1),
                                                          1, 64),
                             scene.info.max_depth, 1);
    // The lane kernels trace a pixel's samples in groups of eight: a pass of fewer leaves lanes
    // idle, so the automatic choice is a whole number of groups, unless the device limits the
    // loop iterations of a launch (work_per_invocation has sized it to that limit).
    if (lanes && options.samples_per_pass <= 0 && device.entry().loop_iteration_limit == 0)
        per_pass = (per_pass + MLT_LANES - 1) / MLT_LANES * MLT_LANES;
    auto snapshot = [&](int done) {
        RenderedImage part = img;
        part.spp = done;
        part.paths = (uint64_t)pixels * (uint64_t)done;
        resolve_pt(device, b, pixels, done, part);
        options.on_snapshot(part);
    };
    PassesRun run = run_passes(device, k, args, pass_arg, pixels, options.spp, per_pass,
                               options.seed, options.russian_roulette, "render", options.quiet,
                               options.control,
                               options.on_snapshot ? std::function<void(int)>(snapshot) : nullptr);
    img.seconds = run.seconds;
    img.spp = run.spp;
    img.paths = (uint64_t)pixels * (uint64_t)run.spp;
    resolve_pt(device, b, pixels, run.spp, img);
    return img;
}

} // namespace mltedit
