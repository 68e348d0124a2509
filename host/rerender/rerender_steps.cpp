#include "host/rerender/rerender_steps.h"

#include "kernels/shared/core/rng.h"

#include <fmt/format.h>

#include <algorithm>

namespace mltedit {

double seconds_since(StageClock::time_point start) {
    return std::chrono::duration<double>(StageClock::now() - start).count();
}

RerenderOutput start_output(const RerenderInput& in) {
    RerenderOutput out;
    out.width = (int)in.scene.info.width;
    out.height = (int)in.scene.info.height;
    return out;
}

double per_pixel(uint64_t mutations, const RerenderOutput& out) {
    return (double)mutations / ((double)out.width * out.height);
}

double blend_reserve_seconds(const RerenderInput& in, const SamplingControl* control) {
    if (!control || !control->timed()) return 0;
    const double pixels = (double)in.scene.info.width * in.scene.info.height;
    return std::min(7e-6 * pixels, 0.25 * std::max(0.0, control->seconds_left()));
}

StageDeadline::StageDeadline(SamplingControl* control, double share, double reserve)
    : control_(control && control->timed() ? control : nullptr) {
    if (!control_) return;
    saved_ = control_->deadline();
    const double stage = std::max(0.0, control_->seconds_left() - reserve) * share;
    control_->set_deadline(SamplingControl::Clock::now() +
                           std::chrono::duration_cast<SamplingControl::Clock::duration>(
                               std::chrono::duration<double>(stage)));
}

StageDeadline::~StageDeadline() {
    if (control_) control_->set_deadline(*saved_);
}

namespace {

// Reuse's and re-render's batch images, and what the chain saw per pixel.
void record_step2_batches(const RerenderInput& in, const MltResult& r, const Step2Batches& b,
                          const std::vector<float>& importance, RerenderOutput& out) {
    for (const std::vector<float>& d : b.d)
        out.reuse_batches.push_back(add(in.source.rgb, d));
    out.rerender_batches = b.f;
    record_chain_metadata(r, true, "step2_", out.metadata);
    std::vector<float> visits(r.visits.size());
    for (size_t p = 0; p < visits.size(); ++p)
        visits[p] = (float)r.visits[p];
    out.importance = replicate(importance, out.width, out.height);
    out.samples = replicate(visits, out.width, out.height);
}

} // namespace

namespace {

// Whether step 2 has an estimate of pixel p that its blend can weigh: the chain visited it, or
// splats reached it in at least two batches (large steps' and the bootstrap pool's, which land
// where the chain seldom goes: on veach-mis, dim pixels beside the plates' highlights whose
// 4096-spp H_M holds a firefly, so that CV and reuse read 10x the truth there). Two batches, so
// that their batch variance rests on more than one batch.
bool step2_estimates_pixel(const MltResult& r, const Step2Batches& b, size_t p) {
    if (r.visits[p] > 0) return true;
    int batches = 0;
    for (size_t k = 0; k < b.f.size(); ++k) {
        const float* f = &b.f[k][3 * p];
        const float* d = &b.d[k][3 * p];
        if (f[0] != 0 || f[1] != 0 || f[2] != 0 || d[0] != 0 || d[1] != 0 || d[2] != 0) ++batches;
    }
    return batches >= 2;
}

// The step-2 estimates of one chain result (final or a snapshot), recorded in `out`.
Step2Result step2_result(const RerenderInput& in, const MltOptions& m, const MltResult& r,
                         const std::vector<float>& importance, RerenderOutput& out) {
    Step2Batches b = step2_batches(r, importance);
    Step2Result s;
    std::vector<float> unused;
    batch_mean_and_variance(b.f, s.mean_f, unused);
    batch_mean_and_variance(b.d, s.mean_d, unused);
    s.moments = m.per_sample ? step2_moments_chain_per_sample(r, importance)
                             : step2_moments_batch(b.d, b.f);
    record_step2_batches(in, r, b, importance, out);
    out.metadata["mltedit:step2_spp"] = fmt::format("{:.4g}", per_pixel(r.mutations, out));
    s.has_samples.resize(r.visits.size());
    for (size_t p = 0; p < r.visits.size(); ++p)
        s.has_samples[p] = step2_estimates_pixel(r, b, p);
    return s;
}

} // namespace

Step2Result run_step2_chain(const RerenderInput& in, const RerenderOptions& o,
                            const std::vector<float>& importance, double spp, const char* stage,
                            RerenderOutput& out, const Step2Finish& finish) {
    auto t = StageClock::now();
    MltOptions m = o.mlt;
    m.target = MLT_TARGET_PAIR;
    m.spp = spp;
    m.seed = (uint32_t)mix64(((uint64_t)o.seed << 32) ^ 0x5732u);
    m.quiet = o.quiet;
    m.importance = importance;
    m.per_sample = o.variance == VarianceMode::PerSample;
    m.control = o.control;
    if (o.on_snapshot && finish)
        m.on_snapshot = [&](const MltResult& part) {
            RerenderOutput partial = out;
            Step2Result s = step2_result(in, m, part, importance, partial);
            finish(s, partial);
            o.on_snapshot(partial);
        };
    MltResult r = run_mlt(in.device, in.program, in.scene, m);
    Step2Result s = step2_result(in, m, r, importance, out);
    out.seconds[stage] = seconds_since(t);
    return s;
}

void blend_reuse_rerender(const RerenderInput& in, const RerenderOptions& o,
                          const std::vector<float>& mean_d, const std::vector<float>& mean_f,
                          const Step2Moments& m2, RerenderOutput& out) {
    auto t = StageClock::now();
    const SourceImage& src = in.source;
    out.reuse = add(src, mean_d);
    out.rerender = RgbImage{out.width, out.height, mean_f};
    out.difference = RgbImage{out.width, out.height, mean_d};
    std::vector<float> sigma = assemble_sigma_2(src.variance, m2);
    sigma = nlmeans_filter(in.device, in.program, out.reuse.rgb,
                           variance_of_sum(src.variance, m2.var_d), sigma, kSigmaEntries2,
                           out.width, out.height, o.nlm);
    BlendResult b = blend_images_2(out.reuse.rgb, out.rerender.rgb, sigma);
    out.final_rgb = RgbImage{out.width, out.height, b.rgb};
    out.weights = RgbImage{out.width, out.height, std::vector<float>(b.rgb.size(), 0.0f)};
    for (size_t p = 0; p < out.weights.pixels(); ++p) {
        out.weights.pixel(p)[1] = b.weights[p * 2];
        out.weights.pixel(p)[2] = b.weights[p * 2 + 1];
    }
    out.variance = RgbImage{out.width, out.height, blend_variance_2(b.weights, src.variance, m2)};
    record_blend_paths(out, b.path_counts);
    out.seconds["blend"] = seconds_since(t);
}

void record_blend_paths(RerenderOutput& out, const std::array<size_t, kBlendPathCount>& counts) {
    out.blend_paths = counts;
    for (int p = 0; p < kBlendPathCount; ++p)
        out.metadata[std::string("mltedit:blend_") + blend_path_name((BlendPath)p)] =
            std::to_string(counts[p]);
}

} // namespace mltedit
