// method_pssmlt.cpp: `--method pssmlt`, T from scratch: single-scene PSSMLT of T alone at
// N1 + N2 mutations per pixel, no use of H_M. Writes the image and its batch-means variance
// only, with the chains' statistics (render_mlt_image) in the metadata.
#include "host/render/path_tracer.h"
#include "host/rerender/rerender_steps.h"

#include <fmt/format.h>

namespace mltedit {

RerenderOutput rerender_pssmlt(const RerenderInput& in, const RerenderOptions& o) {
    RerenderOutput out = start_output(in);
    MltOptions m = o.mlt;
    m.target = MLT_TARGET_LUMINANCE;
    m.spp = o.n1 + o.n2;
    m.seed = o.seed;
    m.quiet = o.quiet;
    RenderedImage img = render_mlt_image(in.device, in.program, in.scene, m, out.metadata);
    out.final_rgb = RgbImage{out.width, out.height, img.mean};
    out.variance = RgbImage{out.width, out.height, img.variance};
    // Its time is metadata only: a from-scratch render is not a stage of the re-render summary.
    out.metadata["mltedit:seconds_pssmlt"] = fmt::format("{:.3f}", img.seconds);
    return out;
}

} // namespace mltedit
