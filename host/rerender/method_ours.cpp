// method_ours.cpp: `--method ours`, the paper's method (ALGORITHM.md §4-§5), N1 + N2 mutations
// per pixel:
//   CV          step 1, the two-scene difference chain: F^CV = H_M + <D>_N1
//   reuse       step 2, the pair chain with Q = Q0 (Y|D~| + eps): F^reu = H_M + <D>_N2
//   re-render   the same chain: F^ren = <F>_N2
//   Σ           3x3 of [CV, reuse, re-render], NL-means filtered with the CV estimate as guide
//   blend       BLUE weights per pixel; with N2 = 0, the CV estimate alone
#include "host/rerender/rerender_steps.h"

#include <fmt/format.h>

#include <cmath>
#include <stdexcept>

namespace mltedit {
namespace {

// The 3x3 box blur of a per-pixel field.
std::vector<float> box_blur3(const std::vector<float>& v, int width, int height) {
    std::vector<float> out(v.size());
    for (int py = 0; py < height; ++py) {
        for (int px = 0; px < width; ++px) {
            double s = 0;
            int n = 0;
            for (int dy = -1; dy <= 1; ++dy)
                for (int dx = -1; dx <= 1; ++dx) {
                    int x = px + dx, yy = py + dy;
                    if (x < 0 || yy < 0 || x >= width || yy >= height) continue;
                    s += v[(size_t)yy * width + x];
                    ++n;
                }
            out[(size_t)py * width + px] = (float)(s / n);
        }
    }
    return out;
}

// The step-2 importance factor per pixel (ALGORITHM.md §4): a 3x3 box blur of Y(|D|) (plus
// `noise` x sqrt(Y(Var<H>_M)), RerenderOptions::importance_noise) plus
// eps = max(0.01 mean, 1e-3 mean Y(H_M)); with relative = k > 0, divided by the 3x3 blur of
// Y(H_M) plus k mean Y(H_M) (RerenderOptions::importance_relative says why).
std::vector<float> step2_importance(const RgbImage& difference, const SourceImage& source,
                                    double noise, double relative) {
    const int width = difference.width, height = difference.height;
    const size_t pixels = difference.pixels();
    std::vector<float> y(pixels);
    for (size_t p = 0; p < pixels; ++p) {
        y[p] = pixel_abs_luminance(difference.rgb, p);
        if (noise > 0 && !source.variance.empty())
            y[p] += (float)(noise * std::sqrt(std::max(0.0f, pixel_luminance(source.variance, p))));
    }
    std::vector<float> blurred = box_blur3(y, width, height);
    double mean_blur = 0, mean_h = 0;
    for (size_t p = 0; p < pixels; ++p) {
        mean_blur += blurred[p];
        mean_h += pixel_luminance(source.rgb, p);
    }
    mean_blur /= (double)pixels;
    mean_h /= (double)pixels;
    float eps = (float)std::fmax(0.01 * mean_blur, 1e-3 * mean_h);
    if (!(eps > 0)) eps = 1e-6f; // a black source and no difference: any positive floor will do
    for (float& v : blurred)
        v += eps;
    if (relative > 0) {
        std::vector<float> h(pixels);
        for (size_t p = 0; p < pixels; ++p)
            h[p] = std::max(0.0f, pixel_luminance(source.rgb, p));
        const std::vector<float> h_blurred = box_blur3(h, width, height);
        const double floor = relative * mean_h;
        if (floor > 0)
            for (size_t p = 0; p < pixels; ++p)
                blurred[p] = (float)(blurred[p] / (h_blurred[p] + floor));
    }
    return blurred;
}

struct ControlVariate {
    std::vector<float> var_d1; // Var<D>_N1, rgb
    bool any_difference;       // b1 > 0: the chain found some D != 0
};

// Step 1's estimates from one chain result (final or a snapshot): <D>_N1 and CV = H_M + <D>_N1
// with the difference and cv layers, the cv batches and the acceptance metadata.
ControlVariate step1_result(const RerenderInput& in, const MltOptions& m, const MltResult& r,
                            RerenderOutput& out) {
    ControlVariate cv;
    out.difference = RgbImage{out.width, out.height, {}};
    batch_mean_and_variance(r.film_a, out.difference.rgb, cv.var_d1);
    if (m.per_sample) cv.var_d1 = per_sample_variance(r);
    out.cv_batches.clear();
    for (const std::vector<float>& d : r.film_a)
        out.cv_batches.push_back(add(in.source.rgb, d));
    out.cv = add(in.source, out.difference.rgb);
    record_chain_metadata(r, true, "step1_", out.metadata);
    out.metadata["mltedit:step1_spp"] = fmt::format("{:.4g}", per_pixel(r.mutations, out));
    double b1 = 0;
    for (double b : r.b)
        b1 += b;
    cv.any_difference = b1 > 0;
    return cv;
}

void cv_alone(const RerenderInput& in, const ControlVariate& cv,
              const std::vector<float>& importance, RerenderOutput& out);

// Step 1: <D>_N1 of D = F - H from the two-scene difference chain, and CV = H_M + <D>_N1. Sets
// the difference and cv layers, the cv batches and step 1's time and acceptance. Its snapshots
// are the CV estimate alone (cv_alone).
ControlVariate control_variate(const RerenderInput& in, const RerenderOptions& o,
                               RerenderOutput& out) {
    auto t = StageClock::now();
    MltOptions m = o.mlt;
    m.target = MLT_TARGET_DIFFERENCE;
    m.spp = o.n1;
    m.seed = o.seed;
    m.quiet = o.quiet;
    m.per_sample = o.variance == VarianceMode::PerSample;
    m.control = o.control;
    if (o.on_snapshot)
        m.on_snapshot = [&](const MltResult& part) {
            RerenderOutput partial = out;
            ControlVariate cv = step1_result(in, m, part, partial);
            cv_alone(in, cv, std::vector<float>(partial.cv.pixels(), 1.0f), partial);
            o.on_snapshot(partial);
        };
    MltResult r = run_mlt(in.device, in.program, in.scene, m);
    ControlVariate cv = step1_result(in, m, r, out);
    out.seconds["step 1"] = seconds_since(t);
    return cv;
}

// N2 = 0: the CV estimate alone, with weights (1, 0, 0) and no step-2 layers.
void cv_alone(const RerenderInput& in, const ControlVariate& cv,
              const std::vector<float>& importance, RerenderOutput& out) {
    const RgbImage zeros{out.width, out.height, std::vector<float>(out.cv.size(), 0.0f)};
    out.final_rgb = out.cv;
    out.variance = RgbImage{out.width, out.height, variance_of_sum(in.source.variance, cv.var_d1)};
    out.reuse = out.rerender = out.weights = out.samples = zeros;
    for (size_t p = 0; p < out.weights.pixels(); ++p)
        out.weights.pixel(p)[0] = 1.0f;
    out.importance = replicate(importance, out.width, out.height);
    std::array<size_t, kBlendPathCount> paths{};
    paths[(int)BlendPath::NoStep2] = out.cv.pixels();
    record_blend_paths(out, paths);
}

// Σ of [CV, reuse, re-render] per pixel, NL-means filtered with the CV estimate as the guide.
std::vector<float> filtered_sigma(const RerenderInput& in, const RerenderOptions& o,
                                  const ControlVariate& cv, const Step2Result& s2,
                                  const RerenderOutput& out) {
    const SourceImage& src = in.source;
    std::vector<float> sigma = assemble_sigma(src.variance, cv.var_d1, s2.moments);
    return nlmeans_filter(in.device, in.program, out.cv.rgb,
                          variance_of_sum(src.variance, cv.var_d1), sigma, kSigmaEntries3,
                          out.width, out.height, o.nlm);
}

// The BLUE blend of the three (CV alone where step 2 left a pixel unvisited), its weights and its
// per-channel variance from the unfiltered moments.
void blend_three(const SourceImage& src, const ControlVariate& cv, const Step2Result& s2,
                 const std::vector<float>& sigma, RerenderOutput& out) {
    BlendResult b =
        blend_images(out.cv.rgb, out.reuse.rgb, out.rerender.rgb, sigma, s2.has_samples);
    out.final_rgb = RgbImage{out.width, out.height, b.rgb};
    out.weights = RgbImage{out.width, out.height, b.weights};
    out.variance = RgbImage{out.width, out.height,
                            blend_variance(b.weights, src.variance, cv.var_d1, s2.moments)};
    record_blend_paths(out, b.path_counts);
}

} // namespace

RerenderOutput rerender_ours(const RerenderInput& in, const RerenderOptions& o) {
    if (!(o.n1 > 0)) throw std::invalid_argument("--method ours needs N1 > 0: step 2 needs D~");
    RerenderOutput out = start_output(in);
    // Under a time budget: step 1 gets N1 / (N1 + N2) of the time, step 2 what is left, and the
    // blend its reserve.
    const double reserve = blend_reserve_seconds(in, o.control);
    ControlVariate cv;
    {
        StageDeadline step1(o.control, o.n2 > 0 ? o.n1 / (o.n1 + o.n2) : 1.0, reserve);
        cv = control_variate(in, o, out); // F^CV = H_M + <D>_N1
    }
    // Q's pixel factor from D~; where nothing differs anywhere step 1 looked (b1 = 0), Q = Q0.
    const std::vector<float> importance =
        cv.any_difference
            ? step2_importance(out.difference, in.source, o.importance_noise, o.importance_relative)
            : std::vector<float>(out.cv.pixels(), 1.0f);
    if (!(o.n2 > 0)) {
        cv_alone(in, cv, importance, out);
        return out;
    }
    // The three estimates so far, blended: step 2's snapshots and its final result.
    auto finish = [&](const Step2Result& s2, RerenderOutput& o2) {
        o2.reuse = add(in.source, s2.mean_d);                    // F^reu = H_M + <D>_N2
        o2.rerender = RgbImage{o2.width, o2.height, s2.mean_f}; // F^ren = <F>_N2
        std::vector<float> sigma = filtered_sigma(in, o, cv, s2, o2);
        blend_three(in.source, cv, s2, sigma, o2);
    };
    Step2Result s2;
    {
        StageDeadline step2(o.control, 1.0, reserve);
        s2 = run_step2_chain(in, o, importance, o.n2, "step 2", out, finish);
    }
    auto t = StageClock::now();
    finish(s2, out);
    out.seconds["blend"] = seconds_since(t);
    return out;
}

} // namespace mltedit
