// rjn16.h: the RJN16 baseline's independent sampling (kernels/rjn16.cl): every sample traced in S
// and in T with single-scene contributions.
#pragma once

#include "host/render/sampling_control.h"

#include <functional>

#include "host/render/estimators.h"
#include "host/cl/device.h"
#include "host/upload/scene_setup.h"

#include <vector>

namespace mltedit {

struct Rjn16Samples {
    int spp = 0;
    std::vector<float> mean_d, mean_f; // rgb per pixel: mean(c^f_T - c^h_S), mean(c^f_T)
    Step2Moments moments;              // per-sample variances of those means and their covariance
    double seconds = 0;
    uint64_t traces = 0; // two per sample
};

// `scene` must be a two-scene upload (materials_s = S, materials_t = T). With a control
// (sampling_control.h) spp is the most it samples, and `snapshot` gets the samples so far
// whenever a snapshot is due.
Rjn16Samples render_rjn16_samples(Device& device, const cl::Program& program,
                                  const DeviceScene& scene, int spp, uint32_t seed,
                                  bool russian_roulette, bool quiet,
                                  SamplingControl* control = nullptr,
                                  const std::function<void(const Rjn16Samples&)>& snapshot = {});

} // namespace mltedit
