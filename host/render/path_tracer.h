// path_tracer.h: independent-sample path tracing on the device (kernels/path_tracer.cl).
#pragma once

#include "host/cl/device.h"
#include "host/cl/kernel_args.h"
#include "host/render/sampling_control.h"
#include "host/upload/lane_support.h"
#include "host/upload/scene_setup.h"

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace mltedit {

struct PathTraceOptions {
    int spp = 16;
    uint32_t seed = 0;
    bool quiet = false;
    // Samples per pixel per kernel launch; 0 chooses about 2^20 paths per launch. Part of the
    // determinism contract: the same value gives the same bits.
    int samples_per_pass = 0;
    // Russian roulette (kernels/shared/integrator/path_sampler.h): on by default for path
    // tracing from scratch, as in pbrt-v4 and Mitsuba; --rr off turns it off.
    bool russian_roulette = true;
    // Eight samples of a pixel traced together and shaded in float8 lanes where the scene's
    // features allow (DeviceScene::lane_kernel; host/upload/lane_support.h), else render_pt.
    // The same estimator either way, other bits; Auto: on CPU devices (lanes_chosen).
    // render --lanes auto|on|off.
    LaneMode lanes = LaneMode::Auto;
    // A time budget, snapshots or cancellation (sampling_control.h); null: spp samples, in passes
    // of samples_per_pass. With a timed control, spp is the most it renders.
    SamplingControl* control = nullptr;
    // Called with the image so far (a valid estimate of its spp) when a snapshot is due.
    std::function<void(const struct RenderedImage&)> on_snapshot;
};

struct RenderedImage {
    int width = 0, height = 0;
    int spp = 0;
    std::vector<float> mean;        // rgb per pixel
    std::vector<float> variance;    // rgb per pixel: variance of the mean (sample variance / spp)
    uint64_t nonfinite_samples = 0; // dropped NaN/Inf samples (reported, never silent)
    double seconds = 0;             // wall time of the kernel passes
    uint64_t paths = 0;             // traced camera paths
    uint64_t rays = 0;              // rays cast (closest-hit and shadow)
    std::string kernel;             // the kernel that rendered it: render_pt or a lane kernel
};

// Renders `scene` (single-scene: scene.info.num_scenes must be 1; to render T upload T's
// materials as the source table).
RenderedImage render_path_traced(Device& device, const cl::Program& program,
                                 const DeviceScene& scene, const PathTraceOptions& options);

// What a pass loop did: its wall time and the samples per pixel it rendered (spp, or fewer when
// a control's deadline or cancellation stopped it).
struct PassesRun {
    double seconds = 0;
    int spp = 0;
};

// The pass loop of the independent-sample kernels (render_pt, render_rjn16): launches `kernel`
// over `pixels` work-items in passes of at most `per_pass` samples per pixel until `spp` are
// done, re-setting the PtPass argument at `pass_arg` (seed, first sample, count, Russian
// roulette) each time, with a progress line "label: ... done/spp spp". With a control, passes
// are sized by its LaunchPacer and `snapshot(done)` is called whenever a snapshot is due.
PassesRun run_passes(Device& device, cl::Kernel& kernel, KernelArgs& args, size_t pass_arg,
                     size_t pixels, int spp, int per_pass, uint32_t seed, bool russian_roulette,
                     const char* label, bool quiet, SamplingControl* control = nullptr,
                     const std::function<void(int)>& snapshot = {});

} // namespace mltedit
