// method_rjn16.cpp: `--method rjn16`, image-space control variates with independent samples
// (ALGORITHM.md §5, RJN16 baseline): N = N1 + N2 samples per pixel, each traced in S and in T,
// give reuse = H_M + mean(c^f_T - c^h_S) and re-render = mean(c^f_T) with per-sample variances,
// blended 2x2. One sample costs two traces (reported as mltedit:traces).
#include "host/rerender/rerender_steps.h"
#include "host/rerender/rjn16.h"

#include <cmath>

namespace mltedit {

RerenderOutput rerender_rjn16(const RerenderInput& in, const RerenderOptions& o) {
    RerenderOutput out = start_output(in);
    // The blend of the samples so far, with their layers: snapshots and the final result.
    auto finish = [&](const Rjn16Samples& s, RerenderOutput& r) {
        r.metadata["mltedit:traces"] = std::to_string(s.traces);
        r.metadata["mltedit:rjn16_spp"] = std::to_string(s.spp);
        blend_reuse_rerender(in, o, s.mean_d, s.mean_f, s.moments, r);
        r.cv = in.source; // no CV estimate: the layer shows H_M
        const size_t pixels = r.cv.pixels();
        r.importance = replicate(std::vector<float>(pixels, 1.0f), r.width, r.height);
        r.samples = replicate(std::vector<float>(pixels, (float)s.spp), r.width, r.height);
    };
    std::function<void(const Rjn16Samples&)> snapshot;
    if (o.on_snapshot)
        snapshot = [&](const Rjn16Samples& s) {
            RerenderOutput partial = out;
            finish(s, partial);
            o.on_snapshot(partial);
        };
    Rjn16Samples s;
    {
        StageDeadline sampling(o.control, 1.0, blend_reserve_seconds(in, o.control));
        s = render_rjn16_samples(in.device, in.program, in.scene, (int)std::lround(o.n1 + o.n2),
                                 o.seed, o.rr_paths, o.quiet, o.control, snapshot);
    }
    out.seconds["rjn16 sampling"] = s.seconds;
    finish(s, out);
    return out;
}

} // namespace mltedit
