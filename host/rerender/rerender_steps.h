// rerender_steps.h: the steps the rerender methods share (ALGORITHM.md §4-§5), so that each
// host/rerender/method_*.cpp reads as its algorithm: the step-2 pair chain (ours, rjn16-mlt) and
// the 2-estimate blend of [reuse, re-render] (rjn16, rjn16-mlt).
#pragma once

#include "host/render/estimators.h"
#include "host/rerender/rerender_methods.h"

#include <chrono>
#include <cstdint>
#include <functional>
#include <optional>
#include <vector>

namespace mltedit {

using StageClock = std::chrono::steady_clock;
double seconds_since(StageClock::time_point start);

// An output of the render's size, with nothing in it yet.
RerenderOutput start_output(const RerenderInput& input);

// The mutations (or samples) per pixel a run reached: total mutations over pixels.
double per_pixel(uint64_t mutations, const RerenderOutput& out);

// Seconds kept back from the sampling for the blend under a time budget: 7 us per pixel, the
// blend's measured cost on PoCL with 2 cores (0.33-0.49 s at 256x256), at most a quarter of the time
// left.
double blend_reserve_seconds(const RerenderInput& input, const SamplingControl* control);

// Under a timed control, a stage's deadline: `share` of the time left to the re-render's
// deadline, less `reserve` seconds for what follows. The re-render's deadline comes back when it
// goes out of scope. Without a timed control it does nothing.
class StageDeadline {
  public:
    StageDeadline(SamplingControl* control, double share, double reserve);
    ~StageDeadline();
    StageDeadline(const StageDeadline&) = delete;
    StageDeadline& operator=(const StageDeadline&) = delete;

  private:
    SamplingControl* control_;
    std::optional<SamplingControl::Clock::time_point> saved_;
};

// The means of the step-2 chain's estimates and their moments.
struct Step2Result {
    std::vector<float> mean_d, mean_f; // <D>_N2 and <F>_N2, rgb
    Step2Moments moments;              // batch or per-sample (RerenderOptions::variance)
    std::vector<uint8_t> has_samples;  // per pixel: step 2 estimates it (step2_estimates_pixel)
};

// The two-scene pair chain with Q = Q0 s, s = `importance` per pixel (ALGORITHM.md §4), at `spp`
// mutations per pixel on step 2's own streams (its estimates must be uncorrelated with step 1's
// <D>). Sets out's reuse and re-render batches, the importance and samples layers, the
// acceptance metadata and out.seconds[stage].
// With options.on_snapshot, whenever a snapshot is due, `finish` completes a copy of `out` from
// the step-2 result so far (the method's blend) and options.on_snapshot gets it;
// mltedit:step2_spp records the mutations per pixel reached.
using Step2Finish = std::function<void(const Step2Result&, RerenderOutput&)>;
Step2Result run_step2_chain(const RerenderInput& input, const RerenderOptions& options,
                            const std::vector<float>& importance, double spp, const char* stage,
                            RerenderOutput& out, const Step2Finish& finish = {});

// The RJN16 baselines' blend: reuse = H_M + <D>, re-render = <F>, their 2x2 Σ NL-means filtered
// with reuse as the guide, and the BLUE blend. Sets reuse, rerender, difference (<D>), the
// final image, weights (w_cv = 0), variance and the blend paths.
void blend_reuse_rerender(const RerenderInput& input, const RerenderOptions& options,
                          const std::vector<float>& mean_d, const std::vector<float>& mean_f,
                          const Step2Moments& moments, RerenderOutput& out);

// The blend's path counts, as out.blend_paths and as mltedit:blend_<path> metadata.
void record_blend_paths(RerenderOutput& out, const std::array<size_t, kBlendPathCount>& counts);

} // namespace mltedit
