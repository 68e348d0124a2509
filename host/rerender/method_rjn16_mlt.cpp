// method_rjn16_mlt.cpp: `--method rjn16-mlt`, the paper's own baseline (ALGORITHM.md §5): the
// step-2 pair chain with Q = Q0 (no step 1, no D~) for all N = N1 + N2 mutations per pixel, and
// the 2x2 blend of [reuse, re-render].
#include "host/rerender/rerender_steps.h"

namespace mltedit {

RerenderOutput rerender_rjn16_mlt(const RerenderInput& in, const RerenderOptions& o) {
    RerenderOutput out = start_output(in);
    const std::vector<float> q0_alone((size_t)out.width * out.height, 1.0f);
    auto finish = [&](const Step2Result& s, RerenderOutput& r) {
        blend_reuse_rerender(in, o, s.mean_d, s.mean_f, s.moments, r);
        r.cv = in.source; // no CV estimate: the layer shows H_M
    };
    Step2Result s;
    {
        StageDeadline chain(o.control, 1.0, blend_reserve_seconds(in, o.control));
        s = run_step2_chain(in, o, q0_alone, o.n1 + o.n2, "rjn16-mlt chain", out, finish);
    }
    finish(s, out);
    return out;
}

} // namespace mltedit
