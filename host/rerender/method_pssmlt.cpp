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
    m.control = o.control;
    auto finish = [&](const RenderedImage& img, RerenderOutput& r) {
        r.final_rgb = RgbImage{r.width, r.height, img.mean};
        r.variance = RgbImage{r.width, r.height, img.variance};
        r.metadata["mltedit:pssmlt_spp"] = std::to_string(img.spp);
    };
    std::function<void(const RenderedImage&)> snapshot;
    if (o.on_snapshot)
        snapshot = [&](const RenderedImage& img) {
            RerenderOutput partial = out;
            finish(img, partial);
            o.on_snapshot(partial);
        };
    RenderedImage img = render_mlt_image(in.device, in.program, in.scene, m, out.metadata, snapshot);
    finish(img, out);
    // Its time is metadata only: a from-scratch render is not a stage of the re-render summary.
    out.metadata["mltedit:seconds_pssmlt"] = fmt::format("{:.3f}", img.seconds);
    return out;
}

} // namespace mltedit
