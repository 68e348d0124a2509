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
    Rjn16Samples s = render_rjn16_samples(in.device, in.program, in.scene,
                                          (int)std::lround(o.n1 + o.n2), o.seed, o.rr_paths,
                                          o.quiet);
    out.seconds["rjn16 sampling"] = s.seconds;
    out.metadata["mltedit:traces"] = std::to_string(s.traces);
    blend_reuse_rerender(in, o, s.mean_d, s.mean_f, s.moments, out);
    out.cv = in.source; // no CV estimate: the layer shows H_M
    const size_t pixels = out.cv.pixels();
    out.importance = replicate(std::vector<float>(pixels, 1.0f), out.width, out.height);
    out.samples = replicate(std::vector<float>(pixels, (float)s.spp), out.width, out.height);
    return out;
}

} // namespace mltedit
